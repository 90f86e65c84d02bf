// The result of a run: every case's verdict, builds, timings and ledger, plus the device
// identity. The one data model that the report, the baseline and merge read and write.
// No Vulkan.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compare/verdict.hpp"
#include "measure/timing.hpp"

namespace asb::result {

// 2: timings carry their method (measure::TimingMethod); verdicts warned and regressed; cases
// carry their changes. Version 1 files are still read.
inline constexpr int results_schema_version = 2;
inline constexpr int oldest_readable_results_schema_version = 1;

struct DeviceIdentity {
    std::string name;         // VkPhysicalDeviceProperties::deviceName
    std::string driver_name;  // VkPhysicalDeviceDriverProperties::driverName
    std::string driver_info;
    std::string driver_version;  // decoded the vendor's way
    uint32_t vendor_id = 0, device_id = 0;
    std::string api_version;
    std::string driver_uuid;  // hex
    // The key baselines are filed under: "<device>-<driver-version>", lower case, [a-z0-9._-].
    std::string baseline_key;
    bool operator==(const DeviceIdentity&) const = default;
};

// A case's verdict. The one set every output uses (console, summary.md, junit.xml, results.json,
// report.html, baselines); verdict_info() says what each means for a run.
//   passed            every check held
//   warned            every MUST held; a SHOULD did not (watertightness, precision): counts by rule
//   regressed         correct, but a timing or size is worse than the baseline's, or B than A
//   failed            a MUST did not hold (or a validation message, a header violation)
//   oracle_disagreement  the device agrees with the reference, not with the case's stated
//                     expectation: an error of the case or of the reference, never the driver's
//   expected_failure  failed, as the baseline's expected-failure list says it does
//   unexpected_pass   passed or warned, but the baseline expects a failure
//   skipped           not run: the device lacks a feature, an optional input is absent
//   error             the case could not run (bad input found late, an exception)
//   crashed           its worker died (a signal)
//   timed_out         its worker outlived the case's timeout
enum class Verdict {
    passed,
    warned,
    regressed,
    failed,
    oracle_disagreement,
    skipped,
    error,
    crashed,
    timed_out,
    expected_failure,
    unexpected_pass
};

// How JUnit carries a verdict.
enum class JunitKind { pass, failure, error, skipped };

struct VerdictInfo {
    Verdict verdict;
    std::string_view name;  // as files spell it
    bool fails_run;         // the run exits 1
    JunitKind junit;
    bool ran;               // the case ran to its comparison (its metrics and timings mean something)
    std::string_view meaning;
};

const VerdictInfo& verdict_info(Verdict verdict);
// Every verdict, worst first: the order reports list and count them in.
const std::vector<Verdict>& verdicts_worst_first();

// Where a case's metric is worse (or better) than what it is compared with: a baseline's runs, or
// side A of an A/B run.
struct MetricChange {
    std::string metric;     // a timing name ("trace:ortho_1m") or an exact metric ("build:grid:..._size")
    bool regression = true; // false: an improvement (reported, never failed)
    std::string against;    // "baseline <key> (3 runs)", "A: <device>"
    std::string model;      // how it was judged: "run-to-run noise", "exact", "interleaved A/B"
    double baseline = 0, current = 0;  // medians (seconds) or exact values
    double relative_change = 0;        // current / baseline - 1
    double ci_low = 0, ci_high = 0;    // interval of relative_change (timings)
    double confidence = 0.99;          // of that interval
    double p_value = 1;                // of the change being noise (timings)
    double threshold = 0;              // the relative change that matters
    bool operator==(const MetricChange&) const = default;
};

// One acceleration-structure build (or compaction / update / serialization step).
struct BuildRecord {
    std::string structure;  // BLAS name or "tlas"
    std::string operation;  // "build", "update", "compact", "serialize", "deserialize", "batched_build"
    uint32_t build_flags = 0;
    uint32_t geometry_count = 0;
    uint64_t primitive_count = 0;
    uint64_t acceleration_structure_size = 0;  // vkGetAccelerationStructureBuildSizesKHR
    uint64_t build_scratch_size = 0;
    uint64_t update_scratch_size = 0;
    std::optional<uint64_t> compacted_size;  // from the query, when compaction was asked for
    std::optional<uint64_t> serialized_size;
    std::optional<double> device_seconds;  // one measurement (timestamps) when not timed repeatedly
};

// Counts of the work a case caused; tests check them against the case's needs.
struct WorkLedger {
    uint64_t structures_built = 0;
    uint64_t structures_reused = 0;  // served by content hash from an earlier build in the run
    uint64_t shaders_compiled = 0;   // shader modules created
    uint64_t pipelines_created = 0;  // created by this case
    uint64_t pipelines_reused = 0;   // created by an earlier case on the same device in the process
    uint64_t pipeline_cache_hits = 0;
    uint64_t bytes_allocated = 0;
    // The memory estimate made before the case ran (runner/memory_estimate.hpp), to hold beside
    // bytes_allocated; 0 in results written before it.
    uint64_t estimated_device_bytes = 0;
    uint64_t estimated_host_bytes = 0;
    uint64_t queries_issued = 0;  // by type name below
    std::map<std::string, uint64_t> queries_by_type;
    uint64_t reference_cache_hits = 0;
    uint64_t reference_computed = 0;
    // Where the time outside the device's timestamps went, in part: creating this case's own
    // pipelines and their shader modules, with each new pipeline's first dispatch (one ray: the
    // driver compiling, at creation or at first dispatch), and computing reference results that
    // were not cached.
    double pipeline_seconds = 0;
    double reference_seconds = 0;
    std::vector<std::string> skipped;  // "compaction: not asked for", ...
    // Cache entries found damaged (path and what is wrong), recomputed and replaced.
    std::vector<std::string> cache_problems;
};

struct CaseResult {
    std::string name;
    std::string file;
    std::string tier;
    std::vector<std::string> tags;
    Verdict verdict = Verdict::error;
    std::string reason;  // why skipped / failed / expected failure
    std::vector<compare::BatchVerdict> batches;
    std::vector<BuildRecord> builds;
    std::map<std::string, measure::TimingStats>
        timings;  // "blas_build:<name>", "tlas_build", "trace:<batch>", ...
    std::map<std::string, double>
        metrics;  // derived: "blas_build_triangles_per_second:<name>", "trace_rays_per_second:<batch>",
                  // "bytes_per_primitive:<name>", "compaction_ratio:<name>", "update_over_rebuild:<name>", ...
    std::map<std::string, std::string>
        facts;  // measured driver facts: "compaction": "compacted size equals original size"
    WorkLedger ledger;
    double wall_seconds = 0;
    double device_seconds = 0;            // sum of timed device work
    double harness_overhead_seconds = 0;  // wall minus device work
    std::vector<std::string> validation_messages;
    // The case loader's warnings: what the case's check cannot observe (model::Case::load_warnings).
    std::vector<std::string> load_warnings;
    // Against a baseline or side A: what got worse (regressions) or better. Filled after the run.
    std::vector<MetricChange> changes;
};

// The number of warnings of each rule over a case's batches ("R2.1 watertightness": 1126).
std::map<std::string, uint64_t> warnings_by_rule(const CaseResult& case_result);

// The case's verdict once its regressions are known: passed, warned and unexpected_pass become
// regressed when a change is a regression; any other verdict stands (a failure stays a failure,
// its regressions listed beside it).
Verdict with_regressions(Verdict verdict, const std::vector<MetricChange>& changes);

// One line of a run's comparison with a baseline, as reports show it.
struct BaselineChange {
    std::string case_name;  // empty for the run as a whole
    std::string kind;       // "verdict_changed", "timing_regression", ... (baseline::ChangeKind's names)
    std::string text;       // for people
    bool regression = false;
    bool informative = true;  // false: counted in one line, listed only in results.json and -v
    bool operator==(const BaselineChange&) const = default;
};

struct BaselineComparison {
    std::string baseline_key;  // of the baseline the run was compared with
    std::string path;
    uint32_t runs = 0;  // runs the baseline is made of
    std::vector<BaselineChange> changes;
    bool operator==(const BaselineComparison&) const = default;
};

// One metric of an A/B run: B's time over A's from interleaved rounds (measure/interleaved.hpp).
struct AbMetric {
    std::string case_name, metric;
    std::string verdict;             // "slower", "faster", "same", "unresolved", "insufficient_data"
    double ratio = 1;                // B / A
    double ci_low = 0, ci_high = 0;  // interval of the ratio
    double coverage = 0;             // its exact coverage
    uint32_t rounds = 0;
    double a_median = 0, b_median = 0;  // medians of the rounds' medians, seconds
    bool operator==(const AbMetric&) const = default;
};

struct AbComparison {
    std::string a_label, b_label;  // as the user named the sides (device, driver, environment)
    DeviceIdentity a_device;       // B's is the run's
    std::string a_run_id;          // side A's results are <run folder>/a/results.json
    double confidence = 0.99, threshold = 0.01;
    std::vector<AbMetric> metrics;
    bool operator==(const AbComparison&) const = default;
};

// Which part of a split selection a run holds (`--shard K/N`); merge checks that its shards are
// parts of one selection, made by one build, and says which are missing.
struct ShardManifest {
    uint32_t index = 0, count = 1;
    uint32_t selected_cases = 0;   // in the whole selection, before it was split
    std::string selection_digest;  // of the whole selection: each case's name and file bytes
    bool operator==(const ShardManifest&) const = default;
};

struct RunResult {
    int schema_version = results_schema_version;
    std::string run_id;       // "YYYYmmdd-HHMMSS-<device>"
    std::string started_utc;  // ISO 8601
    double duration_seconds = 0;
    bool complete = true;  // false when interrupted
    std::string command_line;
    std::string asbench_version;
    std::string asbench_commit;  // the git commit of the build ("unknown", "-dirty"); empty in old files
    DeviceIdentity device;
    std::vector<CaseResult> cases;
    std::optional<BaselineComparison> baseline;  // when the run was compared with one
    std::optional<AbComparison> ab;              // an A/B run: this run is side B
    std::optional<ShardManifest> shard;          // a run of one shard of a selection
};

std::string_view to_string(Verdict);
std::optional<Verdict> verdict_from_string(std::string_view);
bool fails_run(Verdict verdict);
// The run exits 1: it is incomplete, or one of its cases has a verdict that fails a run.
bool fails_run(const RunResult& run);

}  // namespace asb::result
