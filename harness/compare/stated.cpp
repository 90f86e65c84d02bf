#include "compare/stated.hpp"

#include <cmath>
#include <cstdio>

namespace asb::compare {

namespace {

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string outcome_name(const probes::HitRecord& h, bool skip_closest_hit) {
    if (h.outcome == probes::outcome_closest_hit) return "hit";
    if (h.outcome == probes::outcome_miss) return "miss";
    if (h.outcome == probes::outcome_unwritten && skip_closest_hit && h.miss_invocations == 0)
        return "hit";  // SkipClosestHitShader: neither closest-hit nor miss ran
    return "none (outcome " + std::to_string(h.outcome) + ")";
}

}  // namespace

std::vector<StatedDifference> stated_differences(const model::Expectation& e, const probes::HitRecord& h,
                                                 bool skip_closest_hit) {
    std::vector<StatedDifference> out;
    const std::string observed_outcome = outcome_name(h, skip_closest_hit);
    if (e.outcome) {
        const std::string want = *e.outcome == model::ExpectedOutcome::hit ? "hit" : "miss";
        if (observed_outcome != want) out.push_back({"outcome", want, observed_outcome});
    }
    if (e.any_hit_count) {
        const auto& a = *e.any_hit_count;
        const bool holds = a.at_least ? h.any_hit_invocations >= a.count : h.any_hit_invocations == a.count;
        if (!holds)
            out.push_back({"any_hit_invocations", (a.at_least ? ">= " : "") + std::to_string(a.count),
                           std::to_string(h.any_hit_invocations)});
    }
    if (e.miss_index && h.outcome == probes::outcome_miss && h.miss_shader != *e.miss_index)
        out.push_back({"miss_shader", std::to_string(*e.miss_index), std::to_string(h.miss_shader)});
    else if (e.miss_index && h.outcome != probes::outcome_miss && !e.outcome)
        out.push_back({"miss_shader", std::to_string(*e.miss_index), "no miss shader ran (" + observed_outcome + ")"});
    const bool hit_fields = e.t || e.instance || e.custom_index || e.geometry || e.primitive || e.hit_kind ||
                            e.barycentric_u || e.barycentric_v;
    if (!hit_fields) return out;
    if (h.outcome != probes::outcome_closest_hit) {
        // A miss already differs in its outcome when one is stated; otherwise the fields do.
        if (!e.outcome) out.push_back({"outcome", "a hit (its fields are stated)", observed_outcome});
        return out;
    }
    if (e.t) {
        const double tol = e.t_tolerance.value_or(model::default_t_tolerance(*e.t));
        if (!(std::abs(double{h.t} - double{*e.t}) <= tol))
            out.push_back({"t", num(*e.t) + " +- " + num(tol), num(h.t)});
    }
    const double bary_tol = e.barycentric_tolerance.value_or(1e-5);
    const std::pair<const char*, std::pair<const std::optional<float>*, float>> barys[] = {
        {"barycentric_u", {&e.barycentric_u, h.barycentrics[0]}}, {"barycentric_v", {&e.barycentric_v, h.barycentrics[1]}}};
    for (const auto& [field, pair] : barys) {
        const auto& [stated, observed] = pair;
        if (*stated && !(std::abs(double{observed} - double{**stated}) <= bary_tol))
            out.push_back({field, num(**stated) + " +- " + num(bary_tol), num(observed)});
    }
    const std::pair<const char*, std::pair<const std::optional<uint32_t>*, uint32_t>> ids[] = {
        {"instance_id", {&e.instance, h.instance_id}},  {"custom_index", {&e.custom_index, h.custom_index}},
        {"geometry_index", {&e.geometry, h.geometry_index}}, {"primitive_id", {&e.primitive, h.primitive_id}},
        {"hit_kind", {&e.hit_kind, h.hit_kind}}};
    for (const auto& [field, pair] : ids) {
        const auto& [stated, observed] = pair;
        if (*stated && **stated != observed)
            out.push_back({field, std::to_string(**stated), std::to_string(observed)});
    }
    return out;
}

}  // namespace asb::compare
