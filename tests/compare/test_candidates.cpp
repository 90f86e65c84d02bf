// The candidate list (issue 21): with every any-hit ignoring, nothing is committed and every
// candidate of a ray must be reported, in any order. Overlapping boxes and coplanar triangles give
// several candidates at one t; dropping any one of them from the device's record must fail.
#include <gtest/gtest.h>

#include <algorithm>

#include "compare/compare.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

struct CandidateFixture {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
};

// cases/quick/rayquery_candidates.json's scene: two coplanar non-opaque triangles overlapping at
// z = 0 and two overlapping non-opaque boxes in their own instance; rays straight down over the
// overlap.
CandidateFixture candidate_fixture() {
    CandidateFixture f;
    f.scene = make_scene({{triangles({{-4, -4, 0}, {4, -4, 0}, {0, 4, 0}, {-4, 4, 0}, {4, 4, 0}, {0, -4, 0}}, {}, 0)},
                          {aabbs({{-1, -1, -1, 1, 1, 1}, {-0.8f, -0.8f, -2, 1.2f, 1.2f, 0.5f}}, model::AabbShape::box, 0)}},
                         {instance(0, model::identity_3x4, 1), instance(1, model::identity_3x4, 2, 0, 0xFF, 1)});
    f.scene.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::ignore, false},
                              model::HitGroup{true, true, model::AnyHitAction::ignore, true}};
    std::vector<scene::Ray> rays;
    for (float x : {-0.7f, -0.2f, 0.3f, 0.7f})
        for (float y : {-0.6f, 0.1f, 0.65f}) rays.push_back(ray({x, y, 5}, {0, 0, -1}, 0.0f, 100.0f));
    f.batch = batch(rays);
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    return f;
}

TEST(Candidates, EveryCandidateOfOverlappingBoxesAndCoplanarTrianglesMustAppear) {
    const auto f = candidate_fixture();
    const auto clean = perfect_records(f.expected, f.batch, false, true);
    const auto verdict = compare::compare_batch(f.expected, f.batch, clean, {});
    ASSERT_EQ(verdict.failures, 0u);
    for (const auto& er : f.expected.rays) {
        const auto& log = clean.logs[er.ray];
        // Both triangles' any-hits, both boxes' intersections and any-hits.
        ASSERT_EQ(log.count, 6u) << "ray " << er.ray;
        EXPECT_EQ(clean.hits[er.ray].outcome, probes::outcome_miss) << "nothing is committed";
    }
}

TEST(Candidates, DroppingAnyOneCandidateFromTheDeviceRecordIsCaught) {
    const auto f = candidate_fixture();
    const auto clean = perfect_records(f.expected, f.batch, false, true);
    for (uint32_t ray = 0; ray < clean.logs.size(); ++ray) {
        const auto& log = clean.logs[ray];
        for (uint32_t drop = 0; drop < log.count; ++drop) {
            auto mutated = clean;
            auto& m = mutated.logs[ray];
            m.entries.erase(m.entries.begin() + drop);
            --m.count;
            const bool any_hit = log.entries[drop].kind_and_geometry >> 24 == probes::log_kind_any_hit;
            const auto v = compare::compare_batch(f.expected, f.batch, mutated, {});
            EXPECT_GT(v.failures_by_rule.count(any_hit ? "R5.4 any-hit MUST" : "R4 intersection MUST"), 0u)
                << "ray " << ray << " entry " << drop;
        }
    }
}

TEST(Candidates, TheOrderOfCandidatesIsFree) {
    const auto f = candidate_fixture();
    auto reversed = perfect_records(f.expected, f.batch, false, true);
    for (auto& log : reversed.logs) std::reverse(log.entries.begin(), log.entries.end());
    EXPECT_EQ(compare::compare_batch(f.expected, f.batch, reversed, {}).failures, 0u);
}

}  // namespace
}  // namespace asb
