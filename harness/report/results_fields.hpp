// The JSON fields of every struct results.json holds (io/json_fields.hpp), each listed once, in
// file order; results_json.cpp writes and reads them through these. A field that older files lack
// is `defaulted` (absent: the struct's default), with the schema that added it. Internal to the
// report stage.
#pragma once

#include "report/detail.hpp"
#include "result/device_fields.hpp"
#include "result/run_result.hpp"

namespace asb::compare {

template <class V>
void describe(V& v, Mismatch& mismatch) {
    v.field("ray", mismatch.ray);
    v.field("stage", mismatch.stage);
    v.field("field", mismatch.field);
    v.field("rule", mismatch.rule);
    v.field("expected", mismatch.expected);
    v.field("observed", mismatch.observed);
    v.named("severity", mismatch.severity, report::detail::severity_name, report::detail::severity_from_name,
            "severity");
    v.field("reproduce", mismatch.reproduce);
}

template <class V>
void describe(V& v, ErrorStats& stats) {
    v.field("count", stats.count);
    v.field("max_abs", stats.max_abs);
    v.field("max_rel", stats.max_rel);
    v.field("max_ulps", stats.max_ulps);
    v.field("p50_ulps", stats.p50_ulps);
    v.field("p90_ulps", stats.p90_ulps);
    v.field("p99_ulps", stats.p99_ulps);
}

// log_overflows and precision_max_ulps are not in results.json (compare/verdict.hpp).
template <class V>
void describe(V& v, BatchVerdict& batch) {
    v.field("batch", batch.batch);
    v.field("rays", batch.rays);
    v.field("rays_checked", batch.rays_checked);
    v.field("rays_ambiguous", batch.rays_ambiguous);
    v.field("rays_skipped_undefined", batch.rays_skipped_undefined);
    v.field("failures", batch.failures);
    v.field("warnings", batch.warnings);
    v.field("watertight_violations", batch.watertight_violations);
    v.defaulted("statements_checked", batch.statements_checked);  // absent before stated expectations
    v.defaulted("oracle_disagreements", batch.oracle_disagreements);
    v.field("hits_expected", batch.hits_expected);
    v.field("hits_observed", batch.hits_observed);
    v.field("failures_by_rule", batch.failures_by_rule);
    v.defaulted("warnings_by_rule", batch.warnings_by_rule);  // absent from schema 1
    v.field("errors", batch.errors);
    v.field("first_mismatches", batch.first_mismatches);
}

}  // namespace asb::compare

namespace asb::measure {

template <class V>
void describe(V& v, ErrorCurvePoint& point) {
    v.field("repetitions", point.repetitions);
    v.field("time_spent", point.time_spent);
    v.field("relative_error", point.relative_error);
}

template <class V>
void describe(V& v, TimingMethod& method) {
    v.field("kind", method.kind);
    v.field("repetitions_per_submission", method.repetitions_per_submission);
    v.field("submissions", method.submissions);
    v.field("warmup_submissions", method.warmup_submissions);
    v.field("warmup_repetitions", method.warmup_repetitions);
    v.field("warmup_seconds", method.warmup_seconds);
    v.field("settled", method.settled);
    v.defaulted("warmup_medians", method.warmup_medians);  // absent from earlier schema-2 runs
    v.field("idle_seconds", method.idle_seconds);
}

template <class V>
void describe(V& v, TimingStats& stats) {
    v.field("samples", stats.samples);
    v.field("outliers", stats.outliers);
    // Absent from schema 1, whose timings were one repetition per submission after warm-ups.
    if (!v.defaulted("method", stats.method)) {
        stats.method.kind = "schema 1: one repetition per submission";
        v.field("warmups", stats.method.warmup_repetitions);
    }
    v.field("median", stats.median);
    v.field("mad", stats.mad);
    v.field("ci_low", stats.ci_low);
    v.field("ci_high", stats.ci_high);
    v.field("relative_error", stats.relative_error);
    v.field("time_spent", stats.time_spent);
    v.field("target_reached", stats.target_reached);
    v.field("cpu_wall_median", stats.cpu_wall_median);
    v.field("ci_coverage", stats.ci_coverage);
    v.field("error_curve", stats.error_curve);
}

}  // namespace asb::measure

namespace asb::result {

// results.json's device: the identity and the key baselines are filed under.
struct KeyedDevice {
    template <class V>
    void operator()(V& v, DeviceIdentity& device) const {
        describe(v, device);
        v.field("baseline_key", device.baseline_key);
    }
};

template <class V>
void describe(V& v, BuildRecord& build) {
    v.field("structure", build.structure);
    v.field("operation", build.operation);
    v.field("build_flags", build.build_flags);
    v.field("geometry_count", build.geometry_count);
    v.field("primitive_count", build.primitive_count);
    v.field("acceleration_structure_size", build.acceleration_structure_size);
    v.field("build_scratch_size", build.build_scratch_size);
    v.field("update_scratch_size", build.update_scratch_size);
    v.field("compacted_size", build.compacted_size);
    v.field("serialized_size", build.serialized_size);
    v.field("device_seconds", build.device_seconds);
}

template <class V>
void describe(V& v, WorkLedger& ledger) {
    v.field("structures_built", ledger.structures_built);
    v.field("structures_reused", ledger.structures_reused);
    v.field("shaders_compiled", ledger.shaders_compiled);
    v.field("pipelines_created", ledger.pipelines_created);
    v.defaulted("pipelines_reused", ledger.pipelines_reused);  // before pipelines were shared
    v.field("pipeline_cache_hits", ledger.pipeline_cache_hits);
    v.field("bytes_allocated", ledger.bytes_allocated);
    v.defaulted("estimated_device_bytes", ledger.estimated_device_bytes);  // before the estimate
    v.defaulted("estimated_host_bytes", ledger.estimated_host_bytes);
    v.field("queries_issued", ledger.queries_issued);
    v.field("queries_by_type", ledger.queries_by_type);
    v.field("reference_cache_hits", ledger.reference_cache_hits);
    v.field("reference_computed", ledger.reference_computed);
    v.defaulted("pipeline_seconds", ledger.pipeline_seconds);  // before the ledger timed these
    v.defaulted("reference_seconds", ledger.reference_seconds);
    v.field("skipped", ledger.skipped);
    v.defaulted("cache_problems", ledger.cache_problems);
}

template <class V>
void describe(V& v, MetricChange& change) {
    v.field("metric", change.metric);
    v.field("regression", change.regression);
    v.field("against", change.against);
    v.field("model", change.model);
    v.field("baseline", change.baseline);
    v.field("current", change.current);
    v.field("relative_change", change.relative_change);
    v.field("ci_low", change.ci_low);
    v.field("ci_high", change.ci_high);
    v.field("confidence", change.confidence);
    v.field("p_value", change.p_value);
    v.field("threshold", change.threshold);
}

template <class V>
void describe(V& v, CaseResult& case_result) {
    v.field("name", case_result.name);
    v.field("file", case_result.file);
    v.field("tier", case_result.tier);
    v.field("tags", case_result.tags);
    v.named("verdict", case_result.verdict, [](Verdict verdict) { return to_string(verdict); },
            verdict_from_string, "verdict");
    v.field("reason", case_result.reason);
    v.field("batches", case_result.batches);
    v.field("builds", case_result.builds);
    v.field("timings", case_result.timings);
    v.field("metrics", case_result.metrics);
    v.field("facts", case_result.facts);
    v.field("ledger", case_result.ledger);
    v.field("wall_seconds", case_result.wall_seconds);
    v.field("device_seconds", case_result.device_seconds);
    v.field("harness_overhead_seconds", case_result.harness_overhead_seconds);
    v.field("validation_messages", case_result.validation_messages);
    v.defaulted("load_warnings", case_result.load_warnings);  // absent from earlier results
    v.defaulted("changes", case_result.changes);              // absent from schema 1
}

template <class V>
void describe(V& v, BaselineChange& change) {
    v.field("case", change.case_name);
    v.field("kind", change.kind);
    v.field("text", change.text);
    v.field("regression", change.regression);
    v.field("informative", change.informative);
}

template <class V>
void describe(V& v, BaselineComparison& baseline) {
    v.field("baseline_key", baseline.baseline_key);
    v.field("path", baseline.path);
    v.field("runs", baseline.runs);
    v.field("changes", baseline.changes);
}

template <class V>
void describe(V& v, AbMetric& metric) {
    v.field("case", metric.case_name);
    v.field("metric", metric.metric);
    v.field("verdict", metric.verdict);
    v.field("ratio", metric.ratio);
    v.field("ci_low", metric.ci_low);
    v.field("ci_high", metric.ci_high);
    v.field("coverage", metric.coverage);
    v.field("rounds", metric.rounds);
    v.field("a_median", metric.a_median);
    v.field("b_median", metric.b_median);
}

template <class V>
void describe(V& v, AbComparison& ab) {
    v.field("a_label", ab.a_label);
    v.field("b_label", ab.b_label);
    v.object("a_device", ab.a_device, KeyedDevice{});
    v.field("a_run_id", ab.a_run_id);
    v.field("confidence", ab.confidence);
    v.field("threshold", ab.threshold);
    v.field("metrics", ab.metrics);
}

template <class V>
void describe(V& v, ShardManifest& shard) {
    v.field("index", shard.index);
    v.field("count", shard.count);
    v.field("selected_cases", shard.selected_cases);
    v.field("selection_digest", shard.selection_digest);
}

template <class V>
void describe(V& v, RunResult& run) {
    v.field("schema_version", run.schema_version);
    v.field("run_id", run.run_id);
    v.field("started_utc", run.started_utc);
    v.field("duration_seconds", run.duration_seconds);
    v.field("complete", run.complete);
    v.field("command_line", run.command_line);
    v.field("asbench_version", run.asbench_version);
    v.defaulted("asbench_commit", run.asbench_commit);  // empty in old files
    v.field("shard", run.shard);
    v.object("device", run.device, KeyedDevice{});
    v.field("cases", run.cases);
    v.field("baseline", run.baseline);
    v.field("ab", run.ab);
}

}  // namespace asb::result
