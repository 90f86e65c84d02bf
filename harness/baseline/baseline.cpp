// The baseline model: making it from a run, expected failures, and comparing a run with it.
#include "baseline/baseline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

namespace asb::baseline {
namespace {

bool same_double(double a, double b) {
    return a == b || (std::isnan(a) && std::isnan(b));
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

std::string runs_text(const std::vector<TimingRun>& runs, double geometric_median) {
    return "median " + seconds_text(geometric_median) + " (" + std::to_string(runs.size()) + " run" +
           (runs.size() == 1 ? "" : "s") + ")";
}

std::string stats_text(const measure::TimingStats& stats) {
    return "median " + seconds_text(stats.median) + " (" + std::to_string(stats.samples.size()) + " samples)";
}

bool case_ran(result::Verdict verdict) {
    return result::verdict_info(verdict).ran;
}

// The run's cases with their verdicts mapped; throws on duplicate names.
std::map<std::string, const result::CaseResult*> cases_by_name(const result::RunResult& run) {
    std::map<std::string, const result::CaseResult*> cases;
    for (const result::CaseResult& result : run.cases)
        if (!cases.emplace(result.name, &result).second)
            throw BaselineError("run " + run.run_id + ": two cases are named \"" + result.name + "\"");
    return cases;
}

BaselineCase baseline_case_of(const result::CaseResult& result, result::Verdict verdict, const std::string& run_id) {
    BaselineCase entry;
    entry.verdict = verdict;
    entry.reason = result.reason;
    entry.exact_metrics = exact_metrics_of(result);
    entry.facts = result.facts;
    for (const auto& [name, stats] : result.timings)
        if (stats.method.kind != "single") entry.timings[name].push_back(timing_run_of(run_id, stats));
    return entry;
}

void check_runs(const Baseline* existing, const std::vector<result::RunResult>& runs) {
    if (runs.empty()) throw BaselineError("no run to make a baseline of");
    for (const auto& run : runs) {
        if (run.device.baseline_key.empty())
            throw BaselineError("run " + run.run_id + ": the device has no baseline key");
        if (!run.complete)
            throw BaselineError("run " + run.run_id +
                                " is incomplete (it was interrupted): a baseline of it would miss cases");
        if (run.device.baseline_key != runs.back().device.baseline_key)
            throw BaselineError("run " + run.run_id + " is of \"" + run.device.baseline_key + "\", run " +
                                runs.back().run_id + " of \"" + runs.back().device.baseline_key + "\"");
        if (existing != nullptr && existing->baseline_key != run.device.baseline_key)
            throw BaselineError("run " + run.run_id + " is of \"" + run.device.baseline_key +
                                "\", the baseline of \"" + existing->baseline_key + "\"");
    }
}

// The runs' exact metrics of one case must agree: sizes do not move between runs of one driver.
void check_exact_metrics_agree(const std::string& name, const std::vector<const result::CaseResult*>& results,
                               const std::vector<result::RunResult>& runs) {
    for (size_t i = 0; i + 1 < results.size(); ++i) {
        if (!results[i] || !results.back()) continue;
        const auto older = exact_metrics_of(*results[i]), newer = exact_metrics_of(*results.back());
        for (const auto& [metric, value] : newer) {
            auto found = older.find(metric);
            if (found != older.end() && !exactly_equal(found->second, value))
                throw BaselineError("case " + name + ": " + metric + " is " + to_string(found->second) + " in run " +
                                    runs[i].run_id + " and " + to_string(value) + " in run " + runs.back().run_id +
                                    "; a baseline of runs that disagree on sizes would not be one driver's");
        }
    }
}

// Appends `added` to `runs` unless a figure of that run is there, keeping the newest max_timing_runs.
void append_runs(std::vector<TimingRun>& runs, const std::vector<TimingRun>& added) {
    for (const auto& run : added) {
        const bool known = std::any_of(runs.begin(), runs.end(), [&](const TimingRun& r) { return r.run_id == run.run_id; });
        if (!known) runs.push_back(run);
    }
    if (runs.size() > max_timing_runs) runs.erase(runs.begin(), runs.end() - static_cast<std::ptrdiff_t>(max_timing_runs));
}

Baseline build_baseline(const Baseline* existing, const std::vector<result::RunResult>& runs,
                        const UpdateOptions& options) {
    check_runs(existing, runs);
    const result::RunResult& newest = runs.back();
    Baseline baseline;
    baseline.baseline_key = newest.device.baseline_key;
    baseline.device = newest.device;
    if (existing != nullptr) {
        baseline.expected_failures = existing->expected_failures;
        if (options.append) baseline.runs = existing->runs;
    }
    for (const auto& run : runs) {
        const bool known = std::any_of(baseline.runs.begin(), baseline.runs.end(),
                                       [&](const SourceRun& r) { return r.run_id == run.run_id; });
        if (!known) baseline.runs.push_back({run.run_id, run.started_utc, run.asbench_version, run.complete});
    }

    std::vector<std::map<std::string, const result::CaseResult*>> by_run;
    for (const auto& run : runs) by_run.push_back(cases_by_name(run));
    std::string unexpected;
    for (const auto& [name, result] : by_run.back()) {
        const result::Verdict verdict =
            apply_expectation(stored_verdict(*result), baseline.expected_failures.count(name) > 0);
        if (verdict == result::Verdict::expected_failure && !baseline.expected_failures.count(name))
            baseline.expected_failures.emplace(name, result->reason.empty() ? "expected failure" : result->reason);
        if (is_failing(verdict)) {
            unexpected += "\n  " + name + ": " + std::string(result::to_string(verdict));
            if (!result->reason.empty()) unexpected += " (" + result->reason + ")";
        }
        std::vector<const result::CaseResult*> across;
        for (const auto& cases : by_run) {
            auto found = cases.find(name);
            across.push_back(found == cases.end() ? nullptr : found->second);
        }
        check_exact_metrics_agree(name, across, runs);
        BaselineCase entry = baseline_case_of(*result, verdict, newest.run_id);
        entry.timings.clear();
        if (options.append && existing != nullptr)
            if (auto old = existing->cases.find(name); old != existing->cases.end()) entry.timings = old->second.timings;
        for (size_t r = 0; r < runs.size(); ++r) {
            if (!across[r] || !case_ran(across[r]->verdict)) continue;
            for (const auto& [timing, stats] : across[r]->timings)
                if (stats.method.kind != "single") append_runs(entry.timings[timing], {timing_run_of(runs[r].run_id, stats)});
        }
        baseline.cases.emplace(name, std::move(entry));
    }
    if (!unexpected.empty() && !options.allow_unexpected_failures)
        throw BaselineError("run " + newest.run_id +
                            " has unexpected failures; refusing to make it a baseline (allow them "
                            "explicitly, or list them as expected failures):" +
                            unexpected);
    if (existing != nullptr && options.keep_cases_not_in_run)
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
                {ChangeKind::exact_metric_missing, case_name, name, to_string(value), "", false, {}, 0});
        else if (!exactly_equal(value, found->second))
            add(comparison, {ChangeKind::exact_metric_changed,
                             case_name,
                             name,
                             to_string(value),
                             to_string(found->second),
                             options.exact_metric_changes_regress,
                             {}, 0});
    }
    for (const auto& [name, value] : now)
        if (!before.exact_metrics.count(name))
            add(comparison,
                {ChangeKind::exact_metric_added, case_name, name, "", to_string(value), false, {}, 0});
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
            add(comparison, {ChangeKind::fact_changed, case_name, name, old_text, new_text, false, {}, 0});
    }
}

void compare_case_timings(Comparison& comparison, const std::string& case_name, const BaselineCase& before,
                          const result::CaseResult& now, const CompareOptions& options) {
    measure::RunNoiseOptions model = options.timing;
    if (auto t = options.case_thresholds.find(case_name); t != options.case_thresholds.end())
        model.relative_threshold = t->second;
    for (const auto& [name, runs] : before.timings) {
        auto found = now.timings.find(name);
        if (found == now.timings.end()) {
            add(comparison, {ChangeKind::timing_missing, case_name, name, runs_text(runs, runs.empty() ? 0 : runs.back().median), "", false, {}, 0});
            continue;
        }
        if (found->second.method.kind == "single") continue;  // one measurement, not a timing of the case
        std::vector<measure::RunFigure> figures;
        for (const auto& run : runs) figures.push_back(figure_of(run));
        const measure::RunChange change = measure::compare_with_runs(figures, figure_of(found->second), model);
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
            default:
                kind = ChangeKind::timing_insufficient_data;
                break;
        }
        add(comparison, {kind, case_name, name, runs_text(runs, change.baseline_median), stats_text(found->second),
                         kind == ChangeKind::timing_regression, change, model.relative_threshold, model.alpha});
    }
    for (const auto& [name, stats] : now.timings)
        if (!before.timings.count(name) && stats.method.kind != "single")
            add(comparison, {ChangeKind::timing_added, case_name, name, "", stats_text(stats), false, {}, 0});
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

bool TimingRun::operator==(const TimingRun& other) const {
    return run_id == other.run_id && sample_count == other.sample_count && same_double(median, other.median) &&
           same_double(ci_low, other.ci_low) && same_double(ci_high, other.ci_high);
}

TimingRun timing_run_of(const std::string& run_id, const measure::TimingStats& stats) {
    return {run_id, stats.median, stats.ci_low, stats.ci_high, stats.samples.size()};
}

measure::RunFigure figure_of(const TimingRun& run) {
    return {run.median, run.ci_low, run.ci_high, run.sample_count};
}

measure::RunFigure figure_of(const measure::TimingStats& stats) {
    return {stats.median, stats.ci_low, stats.ci_high, stats.samples.size()};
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
           same_device(device, other.device) && runs == other.runs && expected_failures == other.expected_failures &&
           cases == other.cases;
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
    if (observed == result::Verdict::passed || observed == result::Verdict::warned)
        return result::Verdict::unexpected_pass;
    return observed;
}

result::Verdict stored_verdict(const result::CaseResult& result) {
    if (result.verdict != result::Verdict::regressed) return result.verdict;
    return result::warnings_by_rule(result).empty() ? result::Verdict::passed : result::Verdict::warned;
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
    return verdict == result::Verdict::failed || verdict == result::Verdict::oracle_disagreement ||
           verdict == result::Verdict::error ||
           verdict == result::Verdict::crashed || verdict == result::Verdict::timed_out;
}

bool is_timing_derived_metric(std::string_view metric_name) {
    // "_over_": every ratio of two timings (update_over_rebuild, reference_over_trace_seconds,
    // trace_after_updates_over_rebuilt); sizes and their ratios are named otherwise.
    constexpr std::array<std::string_view, 5> markers{"per_second", "seconds", "_over_", "speedup", "overhead"};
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

Baseline from_runs(const std::vector<result::RunResult>& runs, bool allow_unexpected_failures) {
    UpdateOptions options;
    options.allow_unexpected_failures = allow_unexpected_failures;
    options.keep_cases_not_in_run = false;
    return build_baseline(nullptr, runs, options);
}

Baseline from_run(const result::RunResult& run, bool allow_unexpected_failures) {
    return from_runs({run}, allow_unexpected_failures);
}

Baseline update_baseline(const Baseline& existing, const std::vector<result::RunResult>& runs,
                         const UpdateOptions& options) {
    return build_baseline(&existing, runs, options);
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

bool is_informative(ChangeKind kind) {
    return kind != ChangeKind::case_missing && kind != ChangeKind::timing_insufficient_data &&
           kind != ChangeKind::timing_added;
}

std::string describe(const Change& change) {
    std::string text = std::string(to_string(change.kind));
    if (!change.case_name.empty()) text += " " + change.case_name;
    if (!change.item.empty()) text += " [" + change.item + "]";
    text += ": " + (change.baseline_value.empty() ? std::string("(none)") : change.baseline_value) + " -> " +
            (change.current_value.empty() ? std::string("(none)") : change.current_value);
    if (change.timing && change.timing->verdict != measure::ChangeVerdict::insufficient_data) {
        char detail[160];
        std::snprintf(detail, sizeof detail, " (%+.1f%%, 99%% interval %+.1f%% to %+.1f%%, p = %.2g, threshold %.0f%%)",
                      change.timing->relative_change * 100, change.timing->ci_low * 100,
                      change.timing->ci_high * 100, change.timing->p_value, change.threshold * 100);
        text += detail;
    } else if (change.timing) {
        text += " (nothing to judge: a median is not positive)";
    }
    return text;
}

void record_changes(const Comparison& comparison, const Baseline& baseline, result::RunResult& run) {
    std::map<std::string, result::CaseResult*> cases;
    for (auto& c : run.cases) cases[c.name] = &c;
    const std::string against = "baseline " + baseline.baseline_key + " (" + std::to_string(baseline.runs.size()) +
                                " run" + (baseline.runs.size() == 1 ? "" : "s") + ")";
    for (const Change& change : comparison.changes) {
        auto found = cases.find(change.case_name);
        if (found == cases.end()) continue;
        result::MetricChange entry;
        entry.metric = change.item;
        entry.against = against;
        if (change.kind == ChangeKind::timing_regression || change.kind == ChangeKind::timing_improvement) {
            entry.regression = change.kind == ChangeKind::timing_regression;
            entry.model = "run-to-run noise";
            entry.baseline = change.timing->baseline_median;
            entry.current = change.timing->baseline_median * (1 + change.timing->relative_change);
            entry.relative_change = change.timing->relative_change;
            entry.ci_low = change.timing->ci_low;
            entry.ci_high = change.timing->ci_high;
            entry.p_value = change.timing->p_value;
            entry.confidence = 1 - change.alpha;
            entry.threshold = change.threshold;
        } else if (change.kind == ChangeKind::exact_metric_changed && change.regressed) {
            entry.model = "exact";
            entry.baseline = std::strtod(change.baseline_value.c_str(), nullptr);
            entry.current = std::strtod(change.current_value.c_str(), nullptr);
            entry.relative_change = entry.baseline != 0 ? entry.current / entry.baseline - 1 : 0;
            entry.p_value = 0;
        } else {
            continue;
        }
        found->second->changes.push_back(entry);
    }
    for (auto& c : run.cases) c.verdict = result::with_regressions(c.verdict, c.changes);
}

Comparison compare_with_baseline(const Baseline& baseline, const result::RunResult& run,
                                 const CompareOptions& options) {
    Comparison comparison;
    if (baseline.baseline_key != run.device.baseline_key)
        add(comparison, {ChangeKind::device_changed, "", "", baseline.baseline_key, run.device.baseline_key, false, {}, 0});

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
                             {},
                             0});
            continue;
        }
        const result::Verdict verdict =
            apply_expectation(stored_verdict(*now->second), baseline.expected_failures.count(name) > 0);
        const std::string verdict_name(result::to_string(verdict));
        if (before == baseline.cases.end()) {
            add(comparison, {ChangeKind::case_added, name, "", "", verdict_name, regresses(verdict), {}, 0});
            continue;
        }
        if (verdict != before->second.verdict)
            add(comparison, {ChangeKind::verdict_changed,
                             name,
                             "",
                             std::string(result::to_string(before->second.verdict)),
                             verdict_name,
                             regresses(verdict),
                             {},
                             0});
        if (!case_ran(verdict)) continue;
        compare_exact_metrics(comparison, name, before->second, exact_metrics_of(*now->second), options);
        compare_facts(comparison, name, before->second, *now->second);
        compare_case_timings(comparison, name, before->second, *now->second, options);
    }
    return comparison;
}

}  // namespace asb::baseline
