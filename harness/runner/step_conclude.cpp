// The last step of a case (runner/case_steps.hpp): stress metrics over its batches and the verdict.
#include <algorithm>
#include <cstdio>
#include <map>

#include "io/text_format.hpp"
#include "compare/stated.hpp"
#include "runner/case_steps.hpp"

namespace asb::runner {

namespace {

// The API a batch verdict was traced through, from its name ("grid [ray_query@fragment]@frame2").
std::string api_of_batch(const std::string& batch) {
    const auto open = batch.find(" [");
    const auto close = open == std::string::npos ? std::string::npos : batch.find(']', open);
    return close == std::string::npos ? "pipeline" : batch.substr(open + 2, close - open - 2);
}

}  // namespace

void emit_stress_metrics(const model::StressPoint& point, const MissCount& misses, result::CaseResult& r) {
    const std::string x = io::format_number(point.x);  // finite: the loader checks
    struct Totals {
        uint64_t failures = 0, watertight = 0;
        double t_max_ulps = 0, t_p99_ulps = 0, bary_max_abs = 0;
    };
    std::map<std::string, Totals> by_api;
    Totals all;
    for (const auto& b : r.batches) {
        for (Totals* t : {&all, &by_api[api_of_batch(b.batch)]}) {
            t->failures += b.failures;
            t->watertight += b.watertight_violations;
            if (auto it = b.errors.find("t"); it != b.errors.end()) {
                t->t_max_ulps = std::max(t->t_max_ulps, it->second.max_ulps);
                t->t_p99_ulps = std::max(t->t_p99_ulps, it->second.p99_ulps);
            }
            if (auto it = b.errors.find("barycentrics"); it != b.errors.end())
                t->bary_max_abs = std::max(t->bary_max_abs, it->second.max_abs);
        }
    }
    auto emit = [&](const Totals& t, const std::string& api) {
        auto key = [&](const char* what) { return "stress:" + point.series + "/" + what + api + ":" + x; };
        r.metrics[key("t_error_max_ulps")] = t.t_max_ulps;
        r.metrics[key("t_error_p99_ulps")] = t.t_p99_ulps;
        r.metrics[key("barycentric_error_max")] = t.bary_max_abs;
        r.metrics[key("failures")] = static_cast<double>(t.failures);
        r.metrics[key("watertight_violations")] = static_cast<double>(t.watertight);
    };
    const auto pipeline = by_api.find("pipeline");
    emit(pipeline != by_api.end() ? pipeline->second : all, "");
    if (by_api.size() > 1)
        for (const auto& [api, totals] : by_api) emit(totals, "@" + api);
    auto key = [&](const char* what) { return "stress:" + point.series + "/" + what + ":" + x; };
    // The precision class: warnings (R2.4) and, per class judged, the largest error and threshold.
    uint64_t precision = 0;
    std::map<std::string, double> precision_max;
    for (const auto& b : r.batches) {
        if (auto it = b.warnings_by_rule.find(compare::rule_precision); it != b.warnings_by_rule.end())
            precision += it->second;
        if (auto it = b.failures_by_rule.find(compare::rule_precision); it != b.failures_by_rule.end())
            precision += it->second;
        for (const auto& [cls, ulps] : b.precision_max_ulps)
            precision_max[cls] = std::max(precision_max[cls], ulps);
    }
    if (!point.precision_ulps.empty()) r.metrics[key("precision_warnings")] = static_cast<double>(precision);
    for (const model::PrecisionField field : model::precision_fields) {
        const auto& threshold = point.precision_ulps.of(field);
        if (!threshold) continue;
        const std::string name(model::to_string(field));
        r.metrics[key(("precision_" + name + "_max_ulps").c_str())] = precision_max[name];
        r.metrics[key(("precision_" + name + "_threshold_ulps").c_str())] = *threshold;
    }
    if (misses.rays_with_candidates > 0)
        r.metrics["stress:" + point.series + "/miss_rate:" + x] =
            static_cast<double>(misses.missed) / static_cast<double>(misses.rays_with_candidates);
}

void conclude(CaseContext& ctx, const MissCount& misses) {
    auto& r = ctx.result;
    using result::Verdict;
    if (ctx.c.stress) emit_stress_metrics(*ctx.c.stress, misses, r);

    uint64_t failures = 0, warnings = 0, disagreements = 0;
    std::string first, first_disagreement;
    for (const auto& b : r.batches) {
        failures += b.failures;
        warnings += b.warnings;
        disagreements += b.oracle_disagreements;
        for (const auto& m : b.first_mismatches)
            if (first_disagreement.empty() && m.rule == compare::rule_oracle_disagreement)
                first_disagreement = b.batch + " ray " + std::to_string(m.ray) + " " + m.field + ": " +
                                     m.expected + ", observed " + m.observed;
        if (first.empty() && !b.first_mismatches.empty()) {
            const auto& m = b.first_mismatches.front();
            if (m.severity == compare::Severity::failure)
                first = b.batch + " ray " + std::to_string(m.ray) + " " + m.stage + "." + m.field + " (" +
                        m.rule + "): expected " + m.expected + ", observed " + m.observed;
        }
    }
    if (!r.validation_messages.empty()) {
        r.verdict = Verdict::failed;
        r.reason += std::to_string(r.validation_messages.size()) +
                    " validation message(s): " + r.validation_messages[0];
    } else if (failures > 0 || !r.reason.empty()) {
        r.verdict = Verdict::failed;
        r.reason += std::to_string(failures) + " mismatch(es); first: " + first;
    } else if (disagreements > 0) {
        // The device agrees with the reference; the case's statement does not: the case or the
        // reference is wrong, not the driver.
        r.verdict = Verdict::oracle_disagreement;
        r.reason = std::to_string(disagreements) + " oracle disagreement(s) (the device agrees with the reference, "
                   "not with the case's stated expectation); first: " + first_disagreement;
    } else if (warnings > 0) {
        // Every MUST held; a SHOULD did not (--strict makes these failures).
        r.verdict = Verdict::warned;
        r.reason = std::to_string(warnings) + " quality warning(s)";
    } else {
        r.verdict = Verdict::passed;
    }
}

}  // namespace asb::runner
