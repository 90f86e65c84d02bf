// Baselines: what a device and driver did last time, as plain data in JSON, and the comparison of
// a new run against it. One file per device and driver: baselines/<baseline_key>.json, where the
// key is result::DeviceIdentity::baseline_key ("<device>-<driver-version>"). No Vulkan; the JSON
// library stays in the .cpp files.
//
// File format (schema_version 1). Fields in a fixed order, maps sorted by key; doubles
// are written so that they read back bit for bit; non-finite doubles are the strings "inf",
// "-inf" and "nan". Exact metrics keep their type: integers (sizes, counts) or doubles (ratios).
//
//   {
//     "schema_version": 1,
//     "format": "asbench-baseline",
//     "baseline_key": "nvidia-geforce-rtx-4090-550.54.14",
//     "device": { "name": "NVIDIA GeForce RTX 4090", "driver_name": "NVIDIA", "driver_info": "550.54.14",
//                 "driver_version": "550.54.14", "vendor_id": 4318, "device_id": 9860,
//                 "api_version": "1.3.277", "driver_uuid": "9f3c..." },
//     "source_run": { "run_id": "20240611-101500-nvidia-geforce-rtx-4090", "started_utc":
//     "2024-06-11T10:15:00Z",
//                     "asbench_version": "0.1.0" },
//     "expected_failures": { "rt/opaque-flags": "driver ignores VK_GEOMETRY_NO_DUPLICATE_ANY_HIT (bug 1234)"
//     }, "cases": {
//       "tri/basic": {
//         "verdict": "passed",
//         "reason": "",
//         "exact_metrics": { "build:blas0:acceleration_structure_size": 12928,
//                            "compact:blas0:compacted_size": 6400, "compaction_ratio:blas0":
//                            0.4950495049504951 },
//         "facts": { "compaction": "compacted size smaller than original size" },
//         "timings": {
//           "blas_build:blas0": { "sample_count": 23, "median": 0.000101, "mad": 1.2e-06,
//                                 "ci_low": 0.0000995, "ci_high": 0.000103, "ci_coverage": 0.9653,
//                                 "relative_error": 0.0173, "samples": [0.000101, 0.0000998, ...] } }
//       },
//       "rt/opaque-flags": { "verdict": "expected_failure", "reason": "...", ... }
//     }
//   }
//
// "expected_failures" is edited by hand: a case listed there that fails is "expected_failure";
// one that passes is "unexpected_pass" (reported; the entry stays until someone removes it).
// Updating a baseline from a run keeps the list and its reasons. "samples" keeps at most
// max_stored_samples of the samples, evenly thinned in measurement order, so that the U test can
// be run against later runs; "sample_count" is how many were measured; median, MAD and interval
// are of all of them.
//
// Exact metrics of a case: every build record's counts and sizes, keyed
// "<operation>:<structure>:<field>" (fields: build_flags, geometry_count, primitive_count,
// acceleration_structure_size, build_scratch_size, update_scratch_size, compacted_size,
// serialized_size; a structure with the same operation twice gets "#2", "#3", ... on its name),
// and every CaseResult::metrics entry that does not derive from a time (see
// is_timing_derived_metric), under its own name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "measure/statistics.hpp"
#include "measure/timing.hpp"
#include "result/run_result.hpp"

namespace asb::baseline {

inline constexpr int baseline_schema_version = 1;
inline constexpr size_t max_stored_samples = 200;

// Every error of this module: a refused run, a malformed or unreadable file. The message names
// the file (where there is one) and what is wrong.
class BaselineError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// An exact metric: an integer (sizes, counts) or a double (ratios), compared exactly.
using ExactValue = std::variant<uint64_t, double>;
bool exactly_equal(const ExactValue&, const ExactValue&);  // 3 == 3.0; NaN == NaN
std::string to_string(const ExactValue&);

struct TimingSummary {
    uint64_t sample_count = 0;  // measured; `samples` holds at most max_stored_samples of them
    double median = 0, mad = 0, ci_low = 0, ci_high = 0, ci_coverage = 0, relative_error = 0;
    std::vector<double> samples;                  // evenly thinned, in measurement order
    bool operator==(const TimingSummary&) const;  // NaN-aware, like exactly_equal
};
TimingSummary summarize_for_baseline(const measure::TimingStats&, size_t cap = max_stored_samples);
measure::TimingStats to_timing_stats(const TimingSummary&);

struct BaselineCase {
    result::Verdict verdict = result::Verdict::passed;  // after applying expected failures
    std::string reason;
    std::map<std::string, ExactValue> exact_metrics;
    std::map<std::string, std::string> facts;
    std::map<std::string, TimingSummary> timings;
    bool operator==(const BaselineCase&) const;
};

struct Baseline {
    int schema_version = baseline_schema_version;
    std::string baseline_key;
    result::DeviceIdentity device;
    std::string source_run_id, source_started_utc, asbench_version;
    std::map<std::string, std::string> expected_failures;  // case name -> reason
    std::map<std::string, BaselineCase> cases;             // by case name
    bool operator==(const Baseline&) const;
};

// baselines_folder / "<baseline_key>.json". Throws BaselineError when the key is empty or has
// characters outside [a-z0-9._-].
std::filesystem::path baseline_path(const std::filesystem::path& baselines_folder,
                                    const result::DeviceIdentity& device);

// ---- expected failures ----

// failed + expected -> expected_failure; passed + expected -> unexpected_pass; otherwise the
// verdict stands (an expected failure that errors, crashes or times out is still reported as such).
result::Verdict apply_expectation(result::Verdict observed, bool expected_to_fail);
// The case's verdict given the baseline's expected failures (by case name).
result::Verdict expected_verdict(const Baseline&, const result::CaseResult&);
// Rewrites every case's verdict (and its reason, for the two mapped verdicts) in place.
void apply_expected_failures(const Baseline&, result::RunResult&);

// failed, error, crashed, timed_out: the verdicts a baseline refuses unless told.
bool is_failing(result::Verdict);

// ---- making and updating ----

// A metric derives from a time when its kind (the text before the first ':') contains one of
// "per_second", "seconds", "over_rebuild", "speedup", "overhead". Those are neither stored nor
// compared exactly (the timings they come from are compared with the U test).
bool is_timing_derived_metric(std::string_view metric_name);
std::map<std::string, ExactValue> exact_metrics_of(const result::CaseResult&);

// A baseline of this run. Cases whose verdict is expected_failure (already mapped by the runner)
// enter the expected-failure list with their reason. Throws BaselineError listing the cases
// when some failed (is_failing) and allow_unexpected_failures is false, when the run has no
// baseline key, or when two cases share a name.
Baseline from_run(const result::RunResult&, bool allow_unexpected_failures);

// from_run, keeping `existing`'s expected-failure list and reasons (its verdicts are mapped with
// them before the failure check) and, when keep_cases_not_in_run, the cases this run did not
// have (a partial run updates only what it ran). Throws BaselineError also when the run's
// baseline key is not the existing one's.
Baseline update_baseline(const Baseline& existing, const result::RunResult&, bool allow_unexpected_failures,
                         bool keep_cases_not_in_run = true);

// ---- files ----

std::string to_json_text(const Baseline&);
// `source` names the text in error messages (the file path, usually).
Baseline parse_baseline(std::string_view json_text, std::string_view source);
// Atomically (asb::io::write_file_atomically): readers see the old file or the new one, and a
// failing write leaves the old file as it was. Throws BaselineError naming the path.
void write_baseline(const Baseline&, const std::filesystem::path& path);
Baseline read_baseline(const std::filesystem::path& path);

// ---- comparing ----

enum class ChangeKind {
    device_changed,  // baseline of another device or driver: informational
    verdict_changed,
    case_added,
    case_missing,
    exact_metric_changed,
    exact_metric_added,
    exact_metric_missing,
    fact_changed,  // includes a fact that appeared or disappeared
    timing_regression,
    timing_improvement,
    timing_insufficient_data,
    timing_added,
    timing_missing,
};
std::string_view to_string(ChangeKind);

struct Change {
    ChangeKind kind = ChangeKind::verdict_changed;
    std::string case_name;                        // empty for device_changed
    std::string item;                             // metric, fact or timing name; empty for case-level changes
    std::string baseline_value, current_value;    // as text; empty where there is none
    bool regressed = false;                       // counts towards Comparison::regressed
    std::optional<measure::TimingChange> timing;  // the timing kinds
};
std::string describe(const Change&);  // one line for people

struct CompareOptions {
    // The caller picks the threshold by device type: measure::regression_options_for(is_cpu).
    measure::RegressionOptions timing;
    bool exact_metric_changes_regress = true;  // sizes on the same driver should not move
    bool missing_cases_regress = false;        // runs are often filtered to a tier or tag
    bool unexpected_pass_regresses = false;    // reported either way
};

struct Comparison {
    std::vector<Change> changes;               // in case-name order, case-level before item-level
    bool regressed = false;                    // any change with regressed set: exit code 1
    size_t regressions = 0, improvements = 0;  // timing regressions / improvements
};

// Maps the run's verdicts with the baseline's expected failures first. A verdict change regresses
// when the new verdict is failing (or unexpected_pass, if the option says so); a new case when
// it is failing. Metrics and timings are compared for cases that ran (not skipped, error,
// crashed or timed_out) and exist on both sides.
Comparison compare_with_baseline(const Baseline&, const result::RunResult&, const CompareOptions& = {});

}  // namespace asb::baseline
