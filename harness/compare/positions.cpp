#include "compare/positions.hpp"

#include <cmath>

#include "io/text_format.hpp"

namespace asb::compare {

namespace {

using io::format_number;

struct SlotJudge {
    const reference::ExpectedBatch& ex;
    const reference::ExpectedPositions& positions;
    std::vector<PositionFinding>& findings;
    std::vector<PositionSample>& samples;

    void fail(const std::string& stage, const std::string& field, const char* rule, std::string expected,
              std::string observed) {
        findings.push_back({stage, "positions." + field, rule, std::move(expected), std::move(observed)});
    }

    // The ids the slot names must be a triangle the ray can reach; its vertices must be the
    // reference's (exactly, or within the stated tolerance).
    void values(const std::string& stage, const probes::PositionSlot& s) {
        const auto at = "instance " + std::to_string(s.instance_id) + " geometry " + std::to_string(s.geometry_index) +
                        " primitive " + std::to_string(s.primitive_id);
        const reference::ExpectedInstance* inst =
            s.instance_id < ex.instances.size() ? &ex.instances[s.instance_id] : nullptr;
        const reference::ExpectedPositions::Geometry* g =
            inst && inst->active ? positions.find(inst->blas, s.geometry_index) : nullptr;
        if (g == nullptr || !g->triangles || s.primitive_id >= g->primitive_count || !g->active[s.primitive_id]) {
            fail(stage, "primitive", rule_fetch_coverage, "an active triangle of the traced scene", at);
            return;
        }
        static const char* const axis[3] = {"x", "y", "z"};
        for (int k = 0; k < 9; ++k) {
            const double want = g->vertices[size_t{s.primitive_id} * 9 + k];
            const double tol = g->tolerance[size_t{s.primitive_id} * 9 + k];
            const double got = s.vertices[k];
            samples.push_back({got, want});
            const bool ok = tol == 0 ? got == want : std::abs(got - want) <= tol;
            if (!ok)
                fail(stage, "v" + std::to_string(k / 3) + "." + axis[k % 3], rule_fetched_positions,
                     tol == 0 ? format_number(want) + " exactly (" + at + ")" : format_number(want) + " +- " + format_number(tol) + " (" + at + ")",
                     format_number(got));
        }
    }

    void count(const std::string& stage, const probes::PositionSlot& s, uint32_t want, const std::string& why) {
        if (s.count != want)
            fail(stage, "count", rule_fetch_coverage, std::to_string(want) + " (" + why + ")", std::to_string(s.count));
    }
};

bool triangle_kind(uint32_t kind) {
    return kind == reference::hit_kind_front_facing || kind == reference::hit_kind_back_facing;
}

}  // namespace

void check_positions(const reference::ExpectedBatch& expected, const reference::ExpectedPositions& positions,
                     const probes::HitRecord& hit, const probes::PositionRecord& record,
                     std::vector<PositionFinding>& findings, std::vector<PositionSample>& samples) {
    SlotJudge j{expected, positions, findings, samples};
    // The committed slot: written by every closest-hit of a triangle hit, with that hit's ids.
    const auto& committed = record.slot[probes::position_slot_committed];
    const bool triangle_hit = hit.outcome == probes::outcome_closest_hit && triangle_kind(hit.hit_kind);
    j.count("closest_hit", committed, triangle_hit ? hit.closest_hit_invocations : 0,
            triangle_hit ? "one per closest-hit of the triangle hit" : "no closest-hit of a triangle");
    if (committed.count > 0) {
        if (triangle_hit && (committed.instance_id != hit.instance_id || committed.geometry_index != hit.geometry_index ||
                             committed.primitive_id != hit.primitive_id))
            j.fail("closest_hit", "primitive", rule_fetch_coverage,
                   "the hit record's instance " + std::to_string(hit.instance_id) + " geometry " +
                       std::to_string(hit.geometry_index) + " primitive " + std::to_string(hit.primitive_id),
                   "instance " + std::to_string(committed.instance_id) + " geometry " +
                       std::to_string(committed.geometry_index) + " primitive " + std::to_string(committed.primitive_id));
        j.values("closest_hit", committed);
    }
    // The candidate slot: written by every any-hit of a triangle. Without AABBs in the scene every
    // any-hit is one, and the last is the hit record's last any-hit primitive.
    const auto& candidate = record.slot[probes::position_slot_candidate];
    if (!positions.has_aabbs)
        j.count("any_hit", candidate, hit.any_hit_invocations, "one per any-hit (the scene has only triangles)");
    else if (candidate.count > hit.any_hit_invocations)
        j.fail("any_hit", "count", rule_fetch_coverage,
               "at most " + std::to_string(hit.any_hit_invocations) + " (the any-hits)", std::to_string(candidate.count));
    if (candidate.count > 0) {
        if (!positions.has_aabbs && candidate.primitive_id != hit.last_any_hit_primitive)
            j.fail("any_hit", "primitive_id", rule_fetch_coverage,
                   std::to_string(hit.last_any_hit_primitive) + " (the last any-hit's)",
                   std::to_string(candidate.primitive_id));
        j.values("any_hit", candidate);
    }
}

}  // namespace asb::compare
