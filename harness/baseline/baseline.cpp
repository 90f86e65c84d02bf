// The baseline model: making it from a run, expected failures, and comparing a run with it.
#include "baseline/baseline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>

namespace asb::baseline {
namespace {

bool same_double(double a, double b) {
    return a == b || (std::isnan(a) && std::isnan(b));
}

bool same_doubles(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same_double);
}

bool same_device(const result::DeviceIdentity& a, const result::DeviceIdentity& b) {
    return a.name == b.name && a.driver_name == b.driver_name && a.driver_info == b.driver_info &&
           a.driver_version == b.driver_version && a.vendor_id == b.vendor_id && a.device_id == b.device_id &&
           a.api_version == b.api_version && a.driver_uuid == b.driver_uuid &&
           a.baseline_key == b.baseline_key;
}

std::string seconds_text(double seconds) {
    char text[64];
    std::snprintf(text, sizeof text, "%.6g s", seconds);
    return text;
}

std::string summary_text(const TimingSummary& summary) {
    return "median " + seconds_text(summary.median) + " (" + std::to_string(summary.sample_count) +
           " samples)";
}

std::string summary_text(const measure::TimingStats& stats) {
    return "median " + seconds_text(stats.median) + " (" + std::to_string(stats.samples.size()) + " samples)";
}

bool case_ran(result::Verdict verdict) {
    return verdict == result::Verdict::passed || verdict == result::Verdict::failed ||
           verdict == result::Verdict::expected_failure || verdict == result::Verdict::unexpected_pass;
}

// The run's cases with their verdicts mapped; throws on duplicate names.
std::map<std::string, const result::CaseResult*> cases_by_name(const result::RunResult& run) {
    std::map<std::string, const result::CaseResult*> cases;
    for (const result::CaseResult& result : run.cases)
        if (!cases.emplace(result.name, &result).second)
            throw BaselineError("run " + run.run_id + ": two cases are named \"" + result.name + "\"");
    return cases;
}

BaselineCase baseline_case_of(const result::CaseResult& result, result::Verdict verdict) {
    BaselineCase entry;
    entry.verdict = verdict;
    entry.reason = result.reason;
    entry.exact_metrics = exact_metrics_of(result);
    entry.facts = result.facts;
    for (const auto& [name, stats] : result.timings)
        entry.timings.emplace(name, summarize_for_baseline(stats));
    return entry;
}

Baseline build_baseline(const Baseline* existing, const result::RunResult& run,
                        bool allow_unexpected_failures, bool keep_cases_not_in_run) {
    if (run.device.baseline_key.empty())
        throw BaselineError("run " + run.run_id + ": the device has no baseline key");
    if (existing != nullptr && existing->baseline_key != run.device.baseline_key)
        throw BaselineError("run " + run.run_id + " is of \"" + run.device.baseline_key +
                            "\", the baseline of \"" + existing->baseline_key + "\"");
    Baseline baseline;
    baseline.baseline_key = run.device.baseline_key;
    baseline.device = run.device;
    baseline.source_run_id = run.run_id;
    baseline.source_started_utc = run.started_utc;
    baseline.asbench_version = run.asbench_version;
    if (existing != nullptr) baseline.expected_failures = existing->expected_failures;

    std::string unexpected;
    for (const auto& [name, result] : cases_by_name(run)) {
        result::Verdict verdict =
            apply_expectation(result->verdict, baseline.expected_failures.count(name) > 0);
        if (verdict == result::Verdict::expected_failure && !baseline.expected_failures.count(name))
            baseline.expected_failures.emplace(name,
                                               result->reason.empty() ? "expected failure" : result->reason);
        if (is_failing(verdict)) {
            unexpected += "\n  " + name + ": " + std::string(result::to_string(verdict));
            if (!result->reason.empty()) unexpected += " (" + result->reason + ")";
        }
        baseline.cases.emplace(name, baseline_case_of(*result, verdict));
    }
    if (!unexpected.empty() && !allow_unexpected_failures)
        throw BaselineError("run " + run.run_id +
                            " has unexpected failures; refusing to make it a baseline (allow them "
                            "explicitly, or list them as expected failures):" +
                            unexpected);
    if (existing != nullptr && keep_cases_not_in_run)
        for (const auto& [name, entry] : existing->cases) baseline.cases.emplace(name, entry);
    return baseline;
}

void add(Comparison& comparison, Change change) {
    comparison.regressed = comparison.regressed || change.regressed;
    if (change.kind == ChangeKind::timing_regression) ++comparison.regressions;
    if (change.kind == ChangeKind::timing_improvement) ++comparison.improvements;
    comparison.changes.push_back(std::move(change));
}

void compare_exact_metrics(Comparison& comparison, const std::string& case_name, const BaselineCase& before,
                           const std::map<std::string, ExactValue>& now, const CompareOptions& options) {
    for (const auto& [name, value] : before.exact_metrics) {
        auto found = now.find(name);
        if (found == now.end())
            add(comparison,
                {ChangeKind::exact_metric_missing, case_name, name, to_string(value), "", false, {}});
        else if (!exactly_equal(value, found->second))
            add(comparison, {ChangeKind::exact_metric_changed,
                             case_name,
                             name,
                             to_string(value),
                             to_string(found->second),
                             options.exact_metric_changes_regress,
                             {}});
    }
    for (const auto& [name, value] : now)
        if (!before.exact_metrics.count(name))
            add(comparison,
                {ChangeKind::exact_metric_added, case_name, name, "", to_string(value), false, {}});
}

void compare_facts(Comparison& comparison, const std::string& case_name, const BaselineCase& before,
                   const result::CaseResult& now) {
    std::set<std::string> names;
    for (const auto& [name, value] : before.facts) names.insert(name);
    for (const auto& [name, value] : now.facts) names.insert(name);
    for (const std::string& name : names) {
        auto old_value = before.facts.find(name);
        auto new_value = now.facts.find(name);
        std::string old_text = old_value == before.facts.end() ? "" : old_value->second;
        std::string new_text = new_value == now.facts.end() ? "" : new_value->second;
        if (old_value == before.facts.end() || new_value == now.facts.end() || old_text != new_text)
            add(comparison, {ChangeKind::fact_changed, case_name, name, old_text, new_text, false, {}});
    }
}

void compare_case_timings(Comparison& comparison, const std::string& case_name, const BaselineCase& before,
                          const result::CaseResult& now, const CompareOptions& options) {
    for (const auto& [name, summary] : before.timings) {
        auto found = now.timings.find(name);
        if (found == now.timings.end()) {
            add(comparison,
                {ChangeKind::timing_missing, case_name, name, summary_text(summary), "", false, {}});
            continue;
        }
        measure::TimingChange change =
            measure::compare_timings(to_timing_stats(summary), found->second, options.timing);
        ChangeKind kind;
        switch (change.verdict) {
            case measure::ChangeVerdict::unchanged:
                continue;
            case measure::ChangeVerdict::regression:
                kind = ChangeKind::timing_regression;
                break;
            case measure::ChangeVerdict::improvement:
                kind = ChangeKind::timing_improvement;
                break;
            case measure::ChangeVerdict::insufficient_data:
                kind = ChangeKind::timing_insufficient_data;
                break;
            default:
                continue;
        }
        add(comparison, {kind, case_name, name, summary_text(summary), summary_text(found->second),
                         kind == ChangeKind::timing_regression, change});
    }
    for (const auto& [name, stats] : now.timings)
        if (!before.timings.count(name))
            add(comparison, {ChangeKind::timing_added, case_name, name, "", summary_text(stats), false, {}});
}

}  // namespace

bool exactly_equal(const ExactValue& a, const ExactValue& b) {
    if (a.index() == b.index()) {
        if (const uint64_t* integer = std::get_if<uint64_t>(&a)) return *integer == std::get<uint64_t>(b);
        return same_double(std::get<double>(a), std::get<double>(b));
    }
    const uint64_t integer =
        std::holds_alternative<uint64_t>(a) ? std::get<uint64_t>(a) : std::get<uint64_t>(b);
    const double real = std::holds_alternative<double>(a) ? std::get<double>(a) : std::get<double>(b);
    // Equal only when the double is that integer exactly (2^64 and beyond are not).
    return real >= 0 && real < 18446744073709551616.0 && std::floor(real) == real &&
           static_cast<uint64_t>(real) == integer;
}

std::string to_string(const ExactValue& value) {
    if (const uint64_t* integer = std::get_if<uint64_t>(&value)) return std::to_string(*integer);
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", std::get<double>(value));
    return text;
}

bool TimingSummary::operator==(const TimingSummary& other) const {
    return sample_count == other.sample_count && same_double(median, other.median) &&
           same_double(mad, other.mad) && same_double(ci_low, other.ci_low) &&
           same_double(ci_high, other.ci_high) && same_double(ci_coverage, other.ci_coverage) &&
           same_double(relative_error, other.relative_error) && same_doubles(samples, other.samples);
}

bool BaselineCase::operator==(const BaselineCase& other) const {
    if (verdict != other.verdict || reason != other.reason || facts != other.facts ||
        timings != other.timings || exact_metrics.size() != other.exact_metrics.size())
        return false;
    auto theirs = other.exact_metrics.begin();
    for (const auto& [name, value] : exact_metrics) {
        if (name != theirs->first || value.index() != theirs->second.index() ||
            !exactly_equal(value, theirs->second))
            return false;
        ++theirs;
    }
    return true;
}

bool Baseline::operator==(const Baseline& other) const {
    return schema_version == other.schema_version && baseline_key == other.baseline_key &&
           same_device(device, other.device) && source_run_id == other.source_run_id &&
           source_started_utc == other.source_started_utc && asbench_version == other.asbench_version &&
           expected_failures == other.expected_failures && cases == other.cases;
}

TimingSummary summarize_for_baseline(const measure::TimingStats& stats, size_t cap) {
    TimingSummary summary;
    summary.sample_count = stats.samples.size();
    summary.median = stats.median;
    summary.mad = stats.mad;
    summary.ci_low = stats.ci_low;
    summary.ci_high = stats.ci_high;
    summary.ci_coverage = stats.ci_coverage;
    summary.relative_error = stats.relative_error;
    const size_t n = stats.samples.size();
    if (n <= cap) {
        summary.samples = stats.samples;
    } else {
        summary.samples.reserve(cap);
        for (size_t i = 0; i < cap; ++i) summary.samples.push_back(stats.samples[i * n / cap]);
    }
    return summary;
}

measure::TimingStats to_timing_stats(const TimingSummary& summary) {
    measure::TimingStats stats;
    stats.samples = summary.samples;
    stats.median = summary.median;
    stats.mad = summary.mad;
    stats.ci_low = summary.ci_low;
    stats.ci_high = summary.ci_high;
    stats.ci_coverage = summary.ci_coverage;
    stats.relative_error = summary.relative_error;
    return stats;
}

std::filesystem::path baseline_path(const std::filesystem::path& baselines_folder,
                                    const result::DeviceIdentity& device) {
    const std::string& key = device.baseline_key;
    bool valid = !key.empty() && key != "." && key != ".." && std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    });
    if (!valid)
        throw BaselineError("device \"" + device.name + "\": baseline key \"" + key +
                            "\" is empty or has characters outside [a-z0-9._-]");
    return baselines_folder / (key + ".json");
}

result::Verdict apply_expectation(result::Verdict observed, bool expected_to_fail) {
    if (!expected_to_fail) return observed;
    if (observed == result::Verdict::failed) return result::Verdict::expected_failure;
    if (observed == result::Verdict::passed) return result::Verdict::unexpected_pass;
    return observed;
}

result::Verdict expected_verdict(const Baseline& baseline, const result::CaseResult& result) {
    return apply_expectation(result.verdict, baseline.expected_failures.count(result.name) > 0);
}

void apply_expected_failures(const Baseline& baseline, result::RunResult& run) {
    for (result::CaseResult& result : run.cases) {
        auto expectation = baseline.expected_failures.find(result.name);
        if (expectation == baseline.expected_failures.end()) continue;
        result::Verdict mapped = apply_expectation(result.verdict, true);
        if (mapped == result::Verdict::expected_failure)
            result.reason = "expected failure: " + expectation->second +
                            (result.reason.empty() ? "" : " (observed: " + result.reason + ")");
        else if (mapped == result::Verdict::unexpected_pass)
            result.reason = "passed, but expected to fail: " + expectation->second;
        result.verdict = mapped;
    }
}

bool is_failing(result::Verdict verdict) {
    return verdict == result::Verdict::failed || verdict == result::Verdict::error ||
           verdict == result::Verdict::crashed || verdict == result::Verdict::timed_out;
}

bool is_timing_derived_metric(std::string_view metric_name) {
    constexpr std::array<std::string_view, 5> markers{"per_second", "seconds", "over_rebuild", "speedup",
                                                      "overhead"};
    std::string_view kind = metric_name.substr(0, metric_name.find(':'));
    return std::any_of(markers.begin(), markers.end(),
                       [&](std::string_view marker) { return kind.find(marker) != std::string_view::npos; });
}

std::map<std::string, ExactValue> exact_metrics_of(const result::CaseResult& result) {
    std::map<std::string, ExactValue> metrics;
    std::map<std::string, int> occurrences;  // "<operation>:<structure>"
    for (const result::BuildRecord& build : result.builds) {
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on chained operator+ here.
        std::string prefix = build.operation;
        prefix.append(":").append(build.structure);
        int occurrence = ++occurrences[prefix];
        if (occurrence > 1) prefix.append("#").append(std::to_string(occurrence));
        prefix.append(":");
        metrics[prefix + "build_flags"] = uint64_t{build.build_flags};
        metrics[prefix + "geometry_count"] = uint64_t{build.geometry_count};
        metrics[prefix + "primitive_count"] = build.primitive_count;
        metrics[prefix + "acceleration_structure_size"] = build.acceleration_structure_size;
        metrics[prefix + "build_scratch_size"] = build.build_scratch_size;
        metrics[prefix + "update_scratch_size"] = build.update_scratch_size;
        if (build.compacted_size) metrics[prefix + "compacted_size"] = *build.compacted_size;
        if (build.serialized_size) metrics[prefix + "serialized_size"] = *build.serialized_size;
    }
    for (const auto& [name, value] : result.metrics)
        if (!is_timing_derived_metric(name)) metrics[name] = value;
    return metrics;
}

Baseline from_run(const result::RunResult& run, bool allow_unexpected_failures) {
    return build_baseline(nullptr, run, allow_unexpected_failures, false);
}

Baseline update_baseline(const Baseline& existing, const result::RunResult& run,
                         bool allow_unexpected_failures, bool keep_cases_not_in_run) {
    return build_baseline(&existing, run, allow_unexpected_failures, keep_cases_not_in_run);
}

std::string_view to_string(ChangeKind kind) {
    switch (kind) {
        case ChangeKind::device_changed:
            return "device_changed";
        case ChangeKind::verdict_changed:
            return "verdict_changed";
        case ChangeKind::case_added:
            return "case_added";
        case ChangeKind::case_missing:
            return "case_missing";
        case ChangeKind::exact_metric_changed:
            return "exact_metric_changed";
        case ChangeKind::exact_metric_added:
            return "exact_metric_added";
        case ChangeKind::exact_metric_missing:
            return "exact_metric_missing";
        case ChangeKind::fact_changed:
            return "fact_changed";
        case ChangeKind::timing_regression:
            return "timing_regression";
        case ChangeKind::timing_improvement:
            return "timing_improvement";
        case ChangeKind::timing_insufficient_data:
            return "timing_insufficient_data";
        case ChangeKind::timing_added:
            return "timing_added";
        case ChangeKind::timing_missing:
            return "timing_missing";
    }
    return "unknown";
}

std::string describe(const Change& change) {
    std::string text = change.regressed ? "REGRESSION " : "";
    text += std::string(to_string(change.kind));
    if (!change.case_name.empty()) text += " " + change.case_name;
    if (!change.item.empty()) text += " [" + change.item + "]";
    text += ": " + (change.baseline_value.empty() ? std::string("(none)") : change.baseline_value) + " -> " +
            (change.current_value.empty() ? std::string("(none)") : change.current_value);
    if (change.timing && change.timing->verdict != measure::ChangeVerdict::insufficient_data) {
        char detail[96];
        std::snprintf(detail, sizeof detail, " (%+.1f%%, p = %.2g)", change.timing->relative_change * 100,
                      change.timing->p_value);
        text += detail;
    } else if (change.timing) {
        text += " (too few samples to judge)";
    }
    return text;
}

Comparison compare_with_baseline(const Baseline& baseline, const result::RunResult& run,
                                 const CompareOptions& options) {
    Comparison comparison;
    if (baseline.baseline_key != run.device.baseline_key)
        add(comparison,
            {ChangeKind::device_changed, "", "", baseline.baseline_key, run.device.baseline_key, false, {}});

    const std::map<std::string, const result::CaseResult*> current = cases_by_name(run);
    auto regresses = [&](result::Verdict verdict) {
        return is_failing(verdict) ||
               (verdict == result::Verdict::unexpected_pass && options.unexpected_pass_regresses);
    };
    std::set<std::string> names;
    for (const auto& [name, entry] : baseline.cases) names.insert(name);
    for (const auto& [name, result] : current) names.insert(name);

    for (const std::string& name : names) {
        auto before = baseline.cases.find(name);
        auto now = current.find(name);
        if (now == current.end()) {
            add(comparison, {ChangeKind::case_missing,
                             name,
                             "",
                             std::string(result::to_string(before->second.verdict)),
                             "",
                             options.missing_cases_regress,
                             {}});
            continue;
        }
        const result::Verdict verdict = expected_verdict(baseline, *now->second);
        const std::string verdict_name(result::to_string(verdict));
        if (before == baseline.cases.end()) {
            add(comparison, {ChangeKind::case_added, name, "", "", verdict_name, regresses(verdict), {}});
            continue;
        }
        if (verdict != before->second.verdict)
            add(comparison, {ChangeKind::verdict_changed,
                             name,
                             "",
                             std::string(result::to_string(before->second.verdict)),
                             verdict_name,
                             regresses(verdict),
                             {}});
        if (!case_ran(verdict)) continue;
        compare_exact_metrics(comparison, name, before->second, exact_metrics_of(*now->second), options);
        compare_facts(comparison, name, before->second, *now->second);
        compare_case_timings(comparison, name, before->second, *now->second, options);
    }
    return comparison;
}

}  // namespace asb::baseline
