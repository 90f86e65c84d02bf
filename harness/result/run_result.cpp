// The verdict table (declared in result/run_result.hpp): names, what each means for a run, and
// the order reports list them in. Every output reads it; none lists verdicts of its own.
#include "result/run_result.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace asb::result {
namespace {

// Worst first.
constexpr std::array<VerdictInfo, 11> verdict_table{{
    {Verdict::crashed, "crashed", true, JunitKind::failure, false, "its worker died"},
    {Verdict::timed_out, "timed_out", true, JunitKind::failure, false, "its worker outlived the timeout"},
    {Verdict::error, "error", true, JunitKind::error, false, "the case could not run"},
    {Verdict::failed, "failed", true, JunitKind::failure, true, "a MUST rule did not hold"},
    {Verdict::oracle_disagreement, "oracle_disagreement", true, JunitKind::error, true,
     "the device agrees with the reference, not with the case's stated expectation"},
    {Verdict::regressed, "regressed", true, JunitKind::failure, true, "slower or larger than it was"},
    {Verdict::unexpected_pass, "unexpected_pass", false, JunitKind::failure, true,
     "passed, but expected to fail"},
    {Verdict::warned, "warned", false, JunitKind::pass, true, "a SHOULD rule did not hold"},
    {Verdict::expected_failure, "expected_failure", false, JunitKind::pass, true, "failed, as expected"},
    {Verdict::skipped, "skipped", false, JunitKind::skipped, false, "not run"},
    {Verdict::passed, "passed", false, JunitKind::pass, true, "every check held"},
}};

}  // namespace

const VerdictInfo& verdict_info(Verdict verdict) {
    for (const auto& info : verdict_table)
        if (info.verdict == verdict) return info;
    throw std::logic_error("a verdict without a table entry");
}

const std::vector<Verdict>& verdicts_worst_first() {
    static const std::vector<Verdict> order = [] {
        std::vector<Verdict> v;
        for (const auto& info : verdict_table) v.push_back(info.verdict);
        return v;
    }();
    return order;
}

std::string_view to_string(Verdict verdict) {
    return verdict_info(verdict).name;
}

std::optional<Verdict> verdict_from_string(std::string_view name) {
    for (const auto& info : verdict_table)
        if (info.name == name) return info.verdict;
    return std::nullopt;
}

bool fails_run(Verdict verdict) {
    return verdict_info(verdict).fails_run;
}

bool fails_run(const RunResult& run) {
    if (!run.complete) return true;
    for (const auto& c : run.cases)
        if (fails_run(c.verdict)) return true;
    return false;
}

std::map<std::string, uint64_t> warnings_by_rule(const CaseResult& case_result) {
    std::map<std::string, uint64_t> counts;
    for (const auto& batch : case_result.batches)
        for (const auto& [rule, count] : batch.warnings_by_rule) counts[rule] += count;
    return counts;
}

Verdict with_regressions(Verdict verdict, const std::vector<MetricChange>& changes) {
    const bool regressed =
        std::any_of(changes.begin(), changes.end(), [](const MetricChange& c) { return c.regression; });
    if (!regressed) return verdict;
    if (verdict == Verdict::passed || verdict == Verdict::warned || verdict == Verdict::unexpected_pass)
        return Verdict::regressed;
    return verdict;
}

}  // namespace asb::result
