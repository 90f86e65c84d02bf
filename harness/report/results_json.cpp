// results.json: writing and reading the versioned schema documented in reports/README.md.

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/json_double.hpp"
#include "io/json_pointer.hpp"
#include "report/detail.hpp"
#include "report/report.hpp"
#include "result/device_json.hpp"

namespace asb::report {

namespace {

using Json = nlohmann::ordered_json;
using result::BuildRecord;
using result::CaseResult;
using result::DeviceIdentity;
using result::RunResult;
using result::WorkLedger;

// ---- writing ----

Json double_to_json(double value) {
    return io::double_to_json<Json>(value);
}

template <typename T>
Json optional_to_json(const std::optional<T>& value) {
    if (!value) return nullptr;
    if constexpr (std::is_floating_point_v<T>) {
        return double_to_json(*value);
    } else {
        return *value;
    }
}

Json doubles_to_json(const std::vector<double>& values) {
    Json array = Json::array();
    for (double value : values) array.push_back(double_to_json(value));
    return array;
}

Json device_to_json(const DeviceIdentity& device) {
    Json out = result::device_identity_to_json<Json>(device);
    out["baseline_key"] = device.baseline_key;
    return out;
}

Json mismatch_to_json(const compare::Mismatch& mismatch) {
    return Json{{"ray", mismatch.ray},
                {"stage", mismatch.stage},
                {"field", mismatch.field},
                {"rule", mismatch.rule},
                {"expected", mismatch.expected},
                {"observed", mismatch.observed},
                {"severity", detail::severity_name(mismatch.severity)},
                {"reproduce", mismatch.reproduce}};
}

Json error_stats_to_json(const compare::ErrorStats& stats) {
    return Json{{"count", stats.count},
                {"max_abs", double_to_json(stats.max_abs)},
                {"max_rel", double_to_json(stats.max_rel)},
                {"max_ulps", double_to_json(stats.max_ulps)},
                {"p50_ulps", double_to_json(stats.p50_ulps)},
                {"p90_ulps", double_to_json(stats.p90_ulps)},
                {"p99_ulps", double_to_json(stats.p99_ulps)}};
}

Json batch_to_json(const compare::BatchVerdict& batch) {
    Json errors = Json::object();
    for (const auto& [field, stats] : batch.errors) errors[field] = error_stats_to_json(stats);
    Json mismatches = Json::array();
    for (const auto& mismatch : batch.first_mismatches) mismatches.push_back(mismatch_to_json(mismatch));
    Json failures_by_rule = Json::object();
    for (const auto& [rule, count] : batch.failures_by_rule) failures_by_rule[rule] = count;
    Json warnings_by_rule = Json::object();
    for (const auto& [rule, count] : batch.warnings_by_rule) warnings_by_rule[rule] = count;
    return Json{{"batch", batch.batch},
                {"rays", batch.rays},
                {"rays_checked", batch.rays_checked},
                {"rays_ambiguous", batch.rays_ambiguous},
                {"rays_skipped_undefined", batch.rays_skipped_undefined},
                {"failures", batch.failures},
                {"warnings", batch.warnings},
                {"watertight_violations", batch.watertight_violations},
                {"statements_checked", batch.statements_checked},
                {"oracle_disagreements", batch.oracle_disagreements},
                {"hits_expected", batch.hits_expected},
                {"hits_observed", batch.hits_observed},
                {"failures_by_rule", std::move(failures_by_rule)},
                {"warnings_by_rule", std::move(warnings_by_rule)},
                {"errors", std::move(errors)},
                {"first_mismatches", std::move(mismatches)}};
}

Json build_to_json(const BuildRecord& build) {
    return Json{{"structure", build.structure},
                {"operation", build.operation},
                {"build_flags", build.build_flags},
                {"geometry_count", build.geometry_count},
                {"primitive_count", build.primitive_count},
                {"acceleration_structure_size", build.acceleration_structure_size},
                {"build_scratch_size", build.build_scratch_size},
                {"update_scratch_size", build.update_scratch_size},
                {"compacted_size", optional_to_json(build.compacted_size)},
                {"serialized_size", optional_to_json(build.serialized_size)},
                {"device_seconds", optional_to_json(build.device_seconds)}};
}

Json error_curve_to_json(const std::vector<measure::ErrorCurvePoint>& curve) {
    Json out = Json::array();
    for (const auto& p : curve)
        out.push_back(Json{{"repetitions", p.repetitions},
                           {"time_spent", double_to_json(p.time_spent)},
                           {"relative_error", double_to_json(p.relative_error)}});
    return out;
}

Json method_to_json(const measure::TimingMethod& method) {
    return Json{{"kind", method.kind},
                {"repetitions_per_submission", method.repetitions_per_submission},
                {"submissions", method.submissions},
                {"warmup_submissions", method.warmup_submissions},
                {"warmup_repetitions", method.warmup_repetitions},
                {"warmup_seconds", double_to_json(method.warmup_seconds)},
                {"settled", method.settled},
                {"warmup_medians", doubles_to_json(method.warmup_medians)},
                {"idle_seconds", double_to_json(method.idle_seconds)}};
}

Json timing_to_json(const measure::TimingStats& stats) {
    return Json{{"samples", doubles_to_json(stats.samples)},
                {"outliers", stats.outliers},
                {"method", method_to_json(stats.method)},
                {"median", double_to_json(stats.median)},
                {"mad", double_to_json(stats.mad)},
                {"ci_low", double_to_json(stats.ci_low)},
                {"ci_high", double_to_json(stats.ci_high)},
                {"relative_error", double_to_json(stats.relative_error)},
                {"time_spent", double_to_json(stats.time_spent)},
                {"target_reached", stats.target_reached},
                {"cpu_wall_median", double_to_json(stats.cpu_wall_median)},
                {"ci_coverage", double_to_json(stats.ci_coverage)},
                {"error_curve", error_curve_to_json(stats.error_curve)}};
}

Json ledger_to_json(const WorkLedger& ledger) {
    Json queries = Json::object();
    for (const auto& [type, count] : ledger.queries_by_type) queries[type] = count;
    return Json{{"structures_built", ledger.structures_built},
                {"structures_reused", ledger.structures_reused},
                {"shaders_compiled", ledger.shaders_compiled},
                {"pipelines_created", ledger.pipelines_created},
                {"pipelines_reused", ledger.pipelines_reused},
                {"pipeline_cache_hits", ledger.pipeline_cache_hits},
                {"bytes_allocated", ledger.bytes_allocated},
                {"estimated_device_bytes", ledger.estimated_device_bytes},
                {"estimated_host_bytes", ledger.estimated_host_bytes},
                {"queries_issued", ledger.queries_issued},
                {"queries_by_type", std::move(queries)},
                {"reference_cache_hits", ledger.reference_cache_hits},
                {"reference_computed", ledger.reference_computed},
                {"pipeline_seconds", double_to_json(ledger.pipeline_seconds)},
                {"reference_seconds", double_to_json(ledger.reference_seconds)},
                {"skipped", ledger.skipped},
                {"cache_problems", ledger.cache_problems}};
}

Json change_to_json(const result::MetricChange& change) {
    return Json{{"metric", change.metric},
                {"regression", change.regression},
                {"against", change.against},
                {"model", change.model},
                {"baseline", double_to_json(change.baseline)},
                {"current", double_to_json(change.current)},
                {"relative_change", double_to_json(change.relative_change)},
                {"ci_low", double_to_json(change.ci_low)},
                {"ci_high", double_to_json(change.ci_high)},
                {"confidence", double_to_json(change.confidence)},
                {"p_value", double_to_json(change.p_value)},
                {"threshold", double_to_json(change.threshold)}};
}

Json baseline_to_json(const std::optional<result::BaselineComparison>& baseline) {
    if (!baseline) return nullptr;
    Json changes = Json::array();
    for (const auto& change : baseline->changes)
        changes.push_back(Json{{"case", change.case_name},
                               {"kind", change.kind},
                               {"text", change.text},
                               {"regression", change.regression},
                               {"informative", change.informative}});
    return Json{{"baseline_key", baseline->baseline_key},
                {"path", baseline->path},
                {"runs", baseline->runs},
                {"changes", std::move(changes)}};
}

Json ab_to_json(const std::optional<result::AbComparison>& ab) {
    if (!ab) return nullptr;
    Json metrics = Json::array();
    for (const auto& m : ab->metrics)
        metrics.push_back(Json{{"case", m.case_name},
                               {"metric", m.metric},
                               {"verdict", m.verdict},
                               {"ratio", double_to_json(m.ratio)},
                               {"ci_low", double_to_json(m.ci_low)},
                               {"ci_high", double_to_json(m.ci_high)},
                               {"coverage", double_to_json(m.coverage)},
                               {"rounds", m.rounds},
                               {"a_median", double_to_json(m.a_median)},
                               {"b_median", double_to_json(m.b_median)}});
    return Json{{"a_label", ab->a_label},
                {"b_label", ab->b_label},
                {"a_device", device_to_json(ab->a_device)},
                {"a_run_id", ab->a_run_id},
                {"confidence", double_to_json(ab->confidence)},
                {"threshold", double_to_json(ab->threshold)},
                {"metrics", std::move(metrics)}};
}

Json case_to_json(const CaseResult& case_result) {
    Json batches = Json::array();
    for (const auto& batch : case_result.batches) batches.push_back(batch_to_json(batch));
    Json builds = Json::array();
    for (const auto& build : case_result.builds) builds.push_back(build_to_json(build));
    Json timings = Json::object();
    for (const auto& [key, stats] : case_result.timings) timings[key] = timing_to_json(stats);
    Json metrics = Json::object();
    for (const auto& [key, value] : case_result.metrics) metrics[key] = double_to_json(value);
    Json facts = Json::object();
    for (const auto& [key, value] : case_result.facts) facts[key] = value;
    Json changes = Json::array();
    for (const auto& change : case_result.changes) changes.push_back(change_to_json(change));
    return Json{{"name", case_result.name},
                {"file", case_result.file},
                {"tier", case_result.tier},
                {"tags", case_result.tags},
                {"verdict", result::to_string(case_result.verdict)},
                {"reason", case_result.reason},
                {"batches", std::move(batches)},
                {"builds", std::move(builds)},
                {"timings", std::move(timings)},
                {"metrics", std::move(metrics)},
                {"facts", std::move(facts)},
                {"ledger", ledger_to_json(case_result.ledger)},
                {"wall_seconds", double_to_json(case_result.wall_seconds)},
                {"device_seconds", double_to_json(case_result.device_seconds)},
                {"harness_overhead_seconds", double_to_json(case_result.harness_overhead_seconds)},
                {"validation_messages", case_result.validation_messages},
                {"load_warnings", case_result.load_warnings},
                {"changes", std::move(changes)}};
}

// ---- reading ----

std::string type_name(const Json& value) {
    if (value.is_number_unsigned()) return "unsigned integer";
    if (value.is_number_integer()) return "integer";
    if (value.is_number_float()) return "number";
    return value.type_name();
}

// Reads values out of a parsed document, naming the file and JSON pointer in every error.
class Reader {
  public:
    explicit Reader(const std::string& file_label) : file_label_(file_label) {}

    [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
        throw io::json::FieldError(file_label_, pointer, what);
    }

    // A member that must be present.
    const Json& member(const Json& object, const std::string& pointer, const char* key) const {
        require_object(object, pointer);
        auto found = object.find(key);
        if (found == object.end()) fail(pointer, std::string("missing required key \"") + key + "\"");
        return *found;
    }

    void require_object(const Json& value, const std::string& pointer) const {
        if (!value.is_object()) fail(pointer, "expected an object, got " + type_name(value));
    }
    void require_array(const Json& value, const std::string& pointer) const {
        if (!value.is_array()) fail(pointer, "expected an array, got " + type_name(value));
    }

    std::string string_at(const Json& object, const std::string& pointer, const char* key) const {
        return as_string(member(object, pointer, key), child(pointer, key));
    }
    std::string as_string(const Json& value, const std::string& pointer) const {
        if (!value.is_string()) fail(pointer, "expected a string, got " + type_name(value));
        return value.get<std::string>();
    }

    bool bool_at(const Json& object, const std::string& pointer, const char* key) const {
        const Json& value = member(object, pointer, key);
        if (!value.is_boolean()) fail(child(pointer, key), "expected true or false, got " + type_name(value));
        return value.get<bool>();
    }

    uint64_t as_u64(const Json& value, const std::string& pointer) const {
        if (value.is_number_unsigned()) return value.get<uint64_t>();
        if (value.is_number_integer()) fail(pointer, "expected an unsigned integer, got a negative integer");
        fail(pointer, "expected an unsigned integer, got " + type_name(value));
    }
    uint64_t u64_at(const Json& object, const std::string& pointer, const char* key) const {
        return as_u64(member(object, pointer, key), child(pointer, key));
    }
    uint32_t as_u32(const Json& value, const std::string& pointer) const {
        const uint64_t wide = as_u64(value, pointer);
        if (wide > std::numeric_limits<uint32_t>::max()) fail(pointer, "value does not fit 32 bits");
        return static_cast<uint32_t>(wide);
    }
    uint32_t u32_at(const Json& object, const std::string& pointer, const char* key) const {
        return as_u32(member(object, pointer, key), child(pointer, key));
    }

    double as_double(const Json& value, const std::string& pointer) const {
        if (value.is_number()) return value.get<double>();
        if (value.is_string()) {
            const auto& text = value.get_ref<const std::string&>();
            if (auto special = io::double_from_json_string(text)) return *special;
            fail(pointer, "expected a number or \"nan\", \"inf\", \"-inf\", got the string \"" + text + "\"");
        }
        fail(pointer, "expected a number, got " + type_name(value));
    }
    double double_at(const Json& object, const std::string& pointer, const char* key) const {
        return as_double(member(object, pointer, key), child(pointer, key));
    }

    // Optional values: absent or null means none.
    template <typename T, typename Convert>
    std::optional<T> optional_at(const Json& object, const std::string& pointer, const char* key,
                                 Convert convert) const {
        require_object(object, pointer);
        auto found = object.find(key);
        if (found == object.end() || found->is_null()) return std::nullopt;
        return convert(*found, child(pointer, key));
    }

    std::vector<std::string> strings_at(const Json& object, const std::string& pointer,
                                        const char* key) const {
        const Json& array = member(object, pointer, key);
        const std::string here = child(pointer, key);
        require_array(array, here);
        std::vector<std::string> values;
        for (std::size_t i = 0; i < array.size(); ++i) values.push_back(as_string(array[i], index(here, i)));
        return values;
    }

    // Each member of an object-valued key, with its pointer.
    template <typename Visit>
    void for_each_member(const Json& object, const std::string& pointer, const char* key, Visit visit) const {
        const Json& map = member(object, pointer, key);
        const std::string here = child(pointer, key);
        require_object(map, here);
        for (auto it = map.begin(); it != map.end(); ++it) visit(it.key(), it.value(), child(here, it.key()));
    }

    template <typename Visit>
    void for_each_element(const Json& object, const std::string& pointer, const char* key,
                          Visit visit) const {
        const Json& array = member(object, pointer, key);
        const std::string here = child(pointer, key);
        require_array(array, here);
        for (std::size_t i = 0; i < array.size(); ++i) visit(array[i], index(here, i));
    }

    static std::string child(const std::string& pointer, std::string_view key) {
        return io::json::child_pointer(pointer, key);
    }
    static std::string index(const std::string& pointer, std::size_t i) {
        return io::json::child_pointer(pointer, i);
    }

  private:
    const std::string& file_label_;
};

DeviceIdentity device_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    DeviceIdentity device;
    device.name = reader.string_at(object, pointer, "name");
    device.driver_name = reader.string_at(object, pointer, "driver_name");
    device.driver_info = reader.string_at(object, pointer, "driver_info");
    device.driver_version = reader.string_at(object, pointer, "driver_version");
    device.vendor_id = reader.u32_at(object, pointer, "vendor_id");
    device.device_id = reader.u32_at(object, pointer, "device_id");
    device.api_version = reader.string_at(object, pointer, "api_version");
    device.driver_uuid = reader.string_at(object, pointer, "driver_uuid");
    device.baseline_key = reader.string_at(object, pointer, "baseline_key");
    return device;
}

compare::Mismatch mismatch_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    compare::Mismatch mismatch;
    mismatch.ray = reader.u32_at(object, pointer, "ray");
    mismatch.stage = reader.string_at(object, pointer, "stage");
    mismatch.field = reader.string_at(object, pointer, "field");
    mismatch.rule = reader.string_at(object, pointer, "rule");
    mismatch.expected = reader.string_at(object, pointer, "expected");
    mismatch.observed = reader.string_at(object, pointer, "observed");
    const std::string severity = reader.string_at(object, pointer, "severity");
    const auto parsed = detail::severity_from_name(severity);
    if (!parsed) reader.fail(Reader::child(pointer, "severity"), "unknown severity \"" + severity + "\"");
    mismatch.severity = *parsed;
    mismatch.reproduce = reader.string_at(object, pointer, "reproduce");
    return mismatch;
}

compare::ErrorStats error_stats_from_json(const Reader& reader, const Json& object,
                                          const std::string& pointer) {
    compare::ErrorStats stats;
    stats.count = reader.u64_at(object, pointer, "count");
    stats.max_abs = reader.double_at(object, pointer, "max_abs");
    stats.max_rel = reader.double_at(object, pointer, "max_rel");
    stats.max_ulps = reader.double_at(object, pointer, "max_ulps");
    stats.p50_ulps = reader.double_at(object, pointer, "p50_ulps");
    stats.p90_ulps = reader.double_at(object, pointer, "p90_ulps");
    stats.p99_ulps = reader.double_at(object, pointer, "p99_ulps");
    return stats;
}

compare::BatchVerdict batch_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    compare::BatchVerdict batch;
    batch.batch = reader.string_at(object, pointer, "batch");
    batch.rays = reader.u64_at(object, pointer, "rays");
    batch.rays_checked = reader.u64_at(object, pointer, "rays_checked");
    batch.rays_ambiguous = reader.u64_at(object, pointer, "rays_ambiguous");
    batch.rays_skipped_undefined = reader.u64_at(object, pointer, "rays_skipped_undefined");
    batch.failures = reader.u64_at(object, pointer, "failures");
    batch.warnings = reader.u64_at(object, pointer, "warnings");
    batch.watertight_violations = reader.u64_at(object, pointer, "watertight_violations");
    if (object.contains("statements_checked"))  // absent before stated expectations
        batch.statements_checked = reader.u64_at(object, pointer, "statements_checked");
    if (object.contains("oracle_disagreements"))
        batch.oracle_disagreements = reader.u64_at(object, pointer, "oracle_disagreements");
    batch.hits_expected = reader.u64_at(object, pointer, "hits_expected");
    batch.hits_observed = reader.u64_at(object, pointer, "hits_observed");
    reader.for_each_member(object, pointer, "failures_by_rule",
                           [&](const std::string& rule, const Json& value, const std::string& here) {
                               batch.failures_by_rule[rule] = reader.as_u64(value, here);
                           });
    if (object.contains("warnings_by_rule"))  // absent from schema 1
        reader.for_each_member(object, pointer, "warnings_by_rule",
                               [&](const std::string& rule, const Json& value, const std::string& here) {
                                   batch.warnings_by_rule[rule] = reader.as_u64(value, here);
                               });
    reader.for_each_member(object, pointer, "errors",
                           [&](const std::string& field, const Json& value, const std::string& here) {
                               batch.errors[field] = error_stats_from_json(reader, value, here);
                           });
    reader.for_each_element(object, pointer, "first_mismatches",
                            [&](const Json& value, const std::string& here) {
                                batch.first_mismatches.push_back(mismatch_from_json(reader, value, here));
                            });
    return batch;
}

BuildRecord build_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    BuildRecord build;
    build.structure = reader.string_at(object, pointer, "structure");
    build.operation = reader.string_at(object, pointer, "operation");
    build.build_flags = reader.u32_at(object, pointer, "build_flags");
    build.geometry_count = reader.u32_at(object, pointer, "geometry_count");
    build.primitive_count = reader.u64_at(object, pointer, "primitive_count");
    build.acceleration_structure_size = reader.u64_at(object, pointer, "acceleration_structure_size");
    build.build_scratch_size = reader.u64_at(object, pointer, "build_scratch_size");
    build.update_scratch_size = reader.u64_at(object, pointer, "update_scratch_size");
    auto u64 = [&](const Json& value, const std::string& here) { return reader.as_u64(value, here); };
    auto real = [&](const Json& value, const std::string& here) { return reader.as_double(value, here); };
    build.compacted_size = reader.optional_at<uint64_t>(object, pointer, "compacted_size", u64);
    build.serialized_size = reader.optional_at<uint64_t>(object, pointer, "serialized_size", u64);
    build.device_seconds = reader.optional_at<double>(object, pointer, "device_seconds", real);
    return build;
}

measure::TimingStats timing_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    measure::TimingStats stats;
    reader.for_each_element(object, pointer, "samples", [&](const Json& value, const std::string& here) {
        stats.samples.push_back(reader.as_double(value, here));
    });
    reader.for_each_element(object, pointer, "outliers", [&](const Json& value, const std::string& here) {
        stats.outliers.push_back(reader.as_u32(value, here));
    });
    // Absent from schema 1, whose timings were one repetition per submission after warm-ups.
    if (object.contains("method")) {
        const Json& method = reader.member(object, pointer, "method");
        const std::string here = Reader::child(pointer, "method");
        stats.method.kind = reader.string_at(method, here, "kind");
        stats.method.repetitions_per_submission = reader.u32_at(method, here, "repetitions_per_submission");
        stats.method.submissions = reader.u32_at(method, here, "submissions");
        stats.method.warmup_submissions = reader.u32_at(method, here, "warmup_submissions");
        stats.method.warmup_repetitions = reader.u32_at(method, here, "warmup_repetitions");
        stats.method.warmup_seconds = reader.double_at(method, here, "warmup_seconds");
        stats.method.settled = reader.bool_at(method, here, "settled");
        if (method.contains("warmup_medians"))  // absent from earlier schema-2 runs
            reader.for_each_element(method, here, "warmup_medians", [&](const Json& value, const std::string& at) {
                stats.method.warmup_medians.push_back(reader.as_double(value, at));
            });
        stats.method.idle_seconds = reader.double_at(method, here, "idle_seconds");
    } else {
        stats.method.kind = "schema 1: one repetition per submission";
        stats.method.warmup_repetitions = reader.u32_at(object, pointer, "warmups");
    }
    stats.median = reader.double_at(object, pointer, "median");
    stats.mad = reader.double_at(object, pointer, "mad");
    stats.ci_low = reader.double_at(object, pointer, "ci_low");
    stats.ci_high = reader.double_at(object, pointer, "ci_high");
    stats.relative_error = reader.double_at(object, pointer, "relative_error");
    stats.time_spent = reader.double_at(object, pointer, "time_spent");
    stats.target_reached = reader.bool_at(object, pointer, "target_reached");
    stats.cpu_wall_median = reader.double_at(object, pointer, "cpu_wall_median");
    stats.ci_coverage = reader.double_at(object, pointer, "ci_coverage");
    reader.for_each_element(object, pointer, "error_curve", [&](const Json& value, const std::string& here) {
        measure::ErrorCurvePoint p;
        p.repetitions = reader.u32_at(value, here, "repetitions");
        p.time_spent = reader.double_at(value, here, "time_spent");
        p.relative_error = reader.double_at(value, here, "relative_error");
        stats.error_curve.push_back(p);
    });
    return stats;
}

WorkLedger ledger_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    WorkLedger ledger;
    ledger.structures_built = reader.u64_at(object, pointer, "structures_built");
    ledger.structures_reused = reader.u64_at(object, pointer, "structures_reused");
    ledger.shaders_compiled = reader.u64_at(object, pointer, "shaders_compiled");
    ledger.pipelines_created = reader.u64_at(object, pointer, "pipelines_created");
    // Absent from results written before pipelines were shared between cases.
    auto u64 = [&](const Json& value, const std::string& here) { return reader.as_u64(value, here); };
    ledger.pipelines_reused =
        reader.optional_at<uint64_t>(object, pointer, "pipelines_reused", u64).value_or(0);
    ledger.pipeline_cache_hits = reader.u64_at(object, pointer, "pipeline_cache_hits");
    ledger.bytes_allocated = reader.u64_at(object, pointer, "bytes_allocated");
    ledger.estimated_device_bytes =
        reader.optional_at<uint64_t>(object, pointer, "estimated_device_bytes", u64).value_or(0);
    ledger.estimated_host_bytes =
        reader.optional_at<uint64_t>(object, pointer, "estimated_host_bytes", u64).value_or(0);
    ledger.queries_issued = reader.u64_at(object, pointer, "queries_issued");
    reader.for_each_member(object, pointer, "queries_by_type",
                           [&](const std::string& type, const Json& value, const std::string& here) {
                               ledger.queries_by_type[type] = reader.as_u64(value, here);
                           });
    ledger.reference_cache_hits = reader.u64_at(object, pointer, "reference_cache_hits");
    ledger.reference_computed = reader.u64_at(object, pointer, "reference_computed");
    // Absent from results written before the ledger timed these.
    auto real = [&](const Json& value, const std::string& here) { return reader.as_double(value, here); };
    ledger.pipeline_seconds =
        reader.optional_at<double>(object, pointer, "pipeline_seconds", real).value_or(0);
    ledger.reference_seconds =
        reader.optional_at<double>(object, pointer, "reference_seconds", real).value_or(0);
    ledger.skipped = reader.strings_at(object, pointer, "skipped");
    if (object.contains("cache_problems")) ledger.cache_problems = reader.strings_at(object, pointer, "cache_problems");
    return ledger;
}

CaseResult case_from_json(const Reader& reader, const Json& object, const std::string& pointer) {
    CaseResult case_result;
    case_result.name = reader.string_at(object, pointer, "name");
    case_result.file = reader.string_at(object, pointer, "file");
    case_result.tier = reader.string_at(object, pointer, "tier");
    case_result.tags = reader.strings_at(object, pointer, "tags");
    const std::string verdict = reader.string_at(object, pointer, "verdict");
    const auto parsed = result::verdict_from_string(verdict);
    if (!parsed) reader.fail(Reader::child(pointer, "verdict"), "unknown verdict \"" + verdict + "\"");
    case_result.verdict = *parsed;
    case_result.reason = reader.string_at(object, pointer, "reason");
    reader.for_each_element(object, pointer, "batches", [&](const Json& value, const std::string& here) {
        case_result.batches.push_back(batch_from_json(reader, value, here));
    });
    reader.for_each_element(object, pointer, "builds", [&](const Json& value, const std::string& here) {
        case_result.builds.push_back(build_from_json(reader, value, here));
    });
    reader.for_each_member(object, pointer, "timings",
                           [&](const std::string& key, const Json& value, const std::string& here) {
                               case_result.timings[key] = timing_from_json(reader, value, here);
                           });
    reader.for_each_member(object, pointer, "metrics",
                           [&](const std::string& key, const Json& value, const std::string& here) {
                               case_result.metrics[key] = reader.as_double(value, here);
                           });
    reader.for_each_member(object, pointer, "facts",
                           [&](const std::string& key, const Json& value, const std::string& here) {
                               case_result.facts[key] = reader.as_string(value, here);
                           });
    case_result.ledger =
        ledger_from_json(reader, reader.member(object, pointer, "ledger"), Reader::child(pointer, "ledger"));
    case_result.wall_seconds = reader.double_at(object, pointer, "wall_seconds");
    case_result.device_seconds = reader.double_at(object, pointer, "device_seconds");
    case_result.harness_overhead_seconds = reader.double_at(object, pointer, "harness_overhead_seconds");
    case_result.validation_messages = reader.strings_at(object, pointer, "validation_messages");
    if (object.contains("load_warnings"))  // absent from earlier results
        case_result.load_warnings = reader.strings_at(object, pointer, "load_warnings");
    if (object.contains("changes"))  // absent from schema 1
        reader.for_each_element(object, pointer, "changes", [&](const Json& value, const std::string& here) {
            result::MetricChange change;
            change.metric = reader.string_at(value, here, "metric");
            change.regression = reader.bool_at(value, here, "regression");
            change.against = reader.string_at(value, here, "against");
            change.model = reader.string_at(value, here, "model");
            change.baseline = reader.double_at(value, here, "baseline");
            change.current = reader.double_at(value, here, "current");
            change.relative_change = reader.double_at(value, here, "relative_change");
            change.ci_low = reader.double_at(value, here, "ci_low");
            change.ci_high = reader.double_at(value, here, "ci_high");
            change.confidence = reader.double_at(value, here, "confidence");
            change.p_value = reader.double_at(value, here, "p_value");
            change.threshold = reader.double_at(value, here, "threshold");
            case_result.changes.push_back(change);
        });
    return case_result;
}

std::optional<result::AbComparison> ab_from_json(const Reader& reader, const Json& document) {
    if (!document.contains("ab") || document["ab"].is_null()) return std::nullopt;
    const Json& object = document["ab"];
    const std::string pointer = "/ab";
    result::AbComparison ab;
    ab.a_label = reader.string_at(object, pointer, "a_label");
    ab.b_label = reader.string_at(object, pointer, "b_label");
    ab.a_device = device_from_json(reader, reader.member(object, pointer, "a_device"), pointer + "/a_device");
    ab.a_run_id = reader.string_at(object, pointer, "a_run_id");
    ab.confidence = reader.double_at(object, pointer, "confidence");
    ab.threshold = reader.double_at(object, pointer, "threshold");
    reader.for_each_element(object, pointer, "metrics", [&](const Json& value, const std::string& here) {
        result::AbMetric m;
        m.case_name = reader.string_at(value, here, "case");
        m.metric = reader.string_at(value, here, "metric");
        m.verdict = reader.string_at(value, here, "verdict");
        m.ratio = reader.double_at(value, here, "ratio");
        m.ci_low = reader.double_at(value, here, "ci_low");
        m.ci_high = reader.double_at(value, here, "ci_high");
        m.coverage = reader.double_at(value, here, "coverage");
        m.rounds = reader.u32_at(value, here, "rounds");
        m.a_median = reader.double_at(value, here, "a_median");
        m.b_median = reader.double_at(value, here, "b_median");
        ab.metrics.push_back(m);
    });
    return ab;
}

Json shard_to_json(const std::optional<result::ShardManifest>& shard) {
    if (!shard) return nullptr;
    return Json{{"index", shard->index},
                {"count", shard->count},
                {"selected_cases", shard->selected_cases},
                {"selection_digest", shard->selection_digest}};
}

std::optional<result::ShardManifest> shard_from_json(const Reader& reader, const Json& document) {
    if (!document.contains("shard") || document["shard"].is_null()) return std::nullopt;
    const Json& object = document["shard"];
    const std::string pointer = "/shard";
    result::ShardManifest shard;
    shard.index = reader.u32_at(object, pointer, "index");
    shard.count = reader.u32_at(object, pointer, "count");
    shard.selected_cases = reader.u32_at(object, pointer, "selected_cases");
    shard.selection_digest = reader.string_at(object, pointer, "selection_digest");
    if (shard.count == 0 || shard.index >= shard.count)
        reader.fail(pointer, "shard index " + std::to_string(shard.index) + " of " + std::to_string(shard.count) +
                                 ": expected 0 <= index < count");
    return shard;
}

std::optional<result::BaselineComparison> baseline_from_json(const Reader& reader, const Json& document) {
    if (!document.contains("baseline") || document["baseline"].is_null()) return std::nullopt;
    const Json& object = document["baseline"];
    const std::string pointer = "/baseline";
    result::BaselineComparison baseline;
    baseline.baseline_key = reader.string_at(object, pointer, "baseline_key");
    baseline.path = reader.string_at(object, pointer, "path");
    baseline.runs = reader.u32_at(object, pointer, "runs");
    reader.for_each_element(object, pointer, "changes", [&](const Json& value, const std::string& here) {
        result::BaselineChange change;
        change.case_name = reader.string_at(value, here, "case");
        change.kind = reader.string_at(value, here, "kind");
        change.text = reader.string_at(value, here, "text");
        change.regression = reader.bool_at(value, here, "regression");
        change.informative = reader.bool_at(value, here, "informative");
        baseline.changes.push_back(change);
    });
    return baseline;
}

}  // namespace

std::string results_to_json(const RunResult& run) {
    Json cases = Json::array();
    for (const auto& case_result : run.cases) cases.push_back(case_to_json(case_result));
    Json document{{"schema_version", run.schema_version},
                  {"run_id", run.run_id},
                  {"started_utc", run.started_utc},
                  {"duration_seconds", double_to_json(run.duration_seconds)},
                  {"complete", run.complete},
                  {"command_line", run.command_line},
                  {"asbench_version", run.asbench_version},
                  {"asbench_commit", run.asbench_commit},
                  {"shard", shard_to_json(run.shard)},
                  {"device", device_to_json(run.device)},
                  {"cases", std::move(cases)},
                  {"baseline", baseline_to_json(run.baseline)},
                  {"ab", ab_to_json(run.ab)}};
    // Invalid UTF-8 (a driver string, say) is replaced by U+FFFD rather than failing the report.
    return document.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

RunResult results_from_json(std::string_view text, const std::string& file_label) {
    Json document;
    try {
        document = Json::parse(text.begin(), text.end());
    } catch (const Json::parse_error& error) {
        throw std::runtime_error(file_label + ": not valid JSON (byte " + std::to_string(error.byte) +
                                 "): " + error.what());
    }
    const Reader reader(file_label);
    const std::string root;
    const Json& version = reader.member(document, root, "schema_version");
    if (!version.is_number_integer()) {
        reader.fail("/schema_version", "expected an integer, got " + type_name(version));
    }
    const int64_t schema = version.get<int64_t>();
    if (schema < result::oldest_readable_results_schema_version || schema > result::results_schema_version) {
        reader.fail("/schema_version", "schema version " + std::to_string(schema) +
                                           " is not supported (this asbench reads versions " +
                                           std::to_string(result::oldest_readable_results_schema_version) + " to " +
                                           std::to_string(result::results_schema_version) + ")");
    }
    RunResult run;
    run.schema_version = result::results_schema_version;
    run.run_id = reader.string_at(document, root, "run_id");
    run.started_utc = reader.string_at(document, root, "started_utc");
    run.duration_seconds = reader.double_at(document, root, "duration_seconds");
    run.complete = reader.bool_at(document, root, "complete");
    run.command_line = reader.string_at(document, root, "command_line");
    run.asbench_version = reader.string_at(document, root, "asbench_version");
    if (document.contains("asbench_commit")) run.asbench_commit = reader.string_at(document, root, "asbench_commit");
    run.shard = shard_from_json(reader, document);
    run.device = device_from_json(reader, reader.member(document, root, "device"), "/device");
    reader.for_each_element(document, root, "cases", [&](const Json& value, const std::string& here) {
        run.cases.push_back(case_from_json(reader, value, here));
    });
    run.baseline = baseline_from_json(reader, document);
    run.ab = ab_from_json(reader, document);
    return run;
}

}  // namespace asb::report
