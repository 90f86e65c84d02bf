// Position fetch (docs/oracle.md R9, issue 21): the fetched vertices of the any-hit's candidate and
// of the committed hit, against the vertices the reference decodes. The device records here are
// written by the test from the scene's own input vertices (in fp32, as a device computes them):
// exact ones pass, and one wrong component, a wrong primitive or a missing write is caught.
#include <gtest/gtest.h>

#include <cmath>

#include "compare/compare.hpp"
#include "compare/positions.hpp"
#include "perfect_records.hpp"
#include "reference/positions.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

// Geometry 0: two triangles of a quad at z = 0.13, corners that are not short binary fractions.
// Geometry 1: the same quad under a geometry transform (rotation about z, scale 1.1, shifted by 5
// in x). Both non-opaque, reached through one accepting any-hit; two instances, the second moved.
const std::vector<P3> quad = {{-0.93f, -0.71f, 0.13f}, {0.87f, -0.69f, 0.13f}, {0.91f, 0.77f, 0.13f}, {-0.83f, 0.73f, 0.13f}};
const std::vector<uint32_t> quad_indices = {0, 1, 2, 0, 2, 3};
const model::Matrix3x4 moved = {0.3f, -1.1f, 0, 5.3f, 1.1f, 0.3f, 0, 0.1f, 0, 0, 1, -0.3f};
const model::Matrix3x4 second_instance = {1, 0, 0, 0, 0, 1, 0, 20, 0, 0, 1, 0};

struct Fixture {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
    reference::ExpectedPositions positions;
};

// A local point of geometry 1 in BLAS space, in double.
std::array<double, 3> apply(const model::Matrix3x4& m, double x, double y, double z) {
    std::array<double, 3> out{};
    for (int r = 0; r < 3; ++r) out[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
    return out;
}

Fixture fixture() {
    Fixture f;
    scene::Geometry plain = triangles(quad, quad_indices, 0);
    scene::Geometry transformed = triangles(quad, quad_indices, 0);
    set_geometry_transform(transformed, moved);
    f.scene = make_scene({{plain, transformed}}, {instance(0), instance(0, second_instance, 1)});
    f.scene.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::accept, false}};
    std::vector<scene::Ray> rays;
    for (double ty : {0.0, 20.0})
        for (auto [x, y] : {std::pair{0.4, -0.3}, std::pair{-0.4, 0.3}}) {
            rays.push_back(ray({float(x), float(y + ty), 5}, {0, 0, -1}));
            const auto p = apply(moved, x, y, 0.13);
            rays.push_back(ray({float(p[0]), float(p[1] + ty), 5}, {0, 0, -1}));
        }
    f.batch = batch(rays);
    f.batch.sbt_stride = 0;
    const auto state = reference::initial_state(f.scene);
    f.expected = reference::ReferenceScene(state).trace(f.batch, {});
    f.positions = reference::expected_positions(state);
    return f;
}

// What a correct device fetches for `primitive` of `geometry`: the input floats, and with the
// geometry transform the fp32 product (each term rounded, summed left to right).
void fill_slot(probes::PositionSlot& s, uint32_t instance, uint32_t geometry, uint32_t primitive) {
    s.count = 1;
    s.instance_id = instance, s.geometry_index = geometry, s.primitive_id = primitive;
    for (int k = 0; k < 3; ++k) {
        const P3& v = quad[quad_indices[3 * primitive + k]];
        for (int r = 0; r < 3; ++r) {
            float c = v[r];
            if (geometry == 1) {
                const float* m = &moved[4 * r];
                c = m[0] * v[0];
                c += m[1] * v[1];
                c += m[2] * v[2];
                c += m[3];
            }
            s.vertices[3 * k + r] = c;
        }
    }
}

probes::BatchRecords device_records(const Fixture& f) {
    auto rec = perfect_records(f.expected, f.batch, false, false);
    rec.positions.assign(f.batch.rays.size(), probes::PositionRecord{});
    for (uint32_t i = 0; i < rec.hits.size(); ++i) {
        const auto& h = rec.hits[i];
        if (h.outcome != probes::outcome_closest_hit) continue;
        fill_slot(rec.positions[i].slot[probes::position_slot_committed], h.instance_id, h.geometry_index, h.primitive_id);
        fill_slot(rec.positions[i].slot[probes::position_slot_candidate], h.instance_id, h.geometry_index, h.primitive_id);
    }
    return rec;
}

compare::BatchVerdict judge(const Fixture& f, const probes::BatchRecords& rec) {
    compare::CompareOptions options;
    options.positions = &f.positions;
    return compare::compare_batch(f.expected, f.batch, rec, options);
}

TEST(PositionFetch, EveryRayHitsOneTriangleOfEachGeometryAndInstance) {
    const auto f = fixture();
    const auto rec = device_records(f);
    uint32_t by_geometry[2] = {0, 0}, by_instance[2] = {0, 0};
    for (const auto& h : rec.hits) {
        ASSERT_EQ(h.outcome, probes::outcome_closest_hit);
        ASSERT_EQ(h.any_hit_invocations, 1u);
        ++by_geometry[h.geometry_index], ++by_instance[h.instance_id];
    }
    EXPECT_EQ(by_geometry[0], 4u);
    EXPECT_EQ(by_geometry[1], 4u);
    EXPECT_EQ(by_instance[1], 4u);
}

TEST(PositionFetch, TheDecodedVerticesPassExactlyAndTheFp32TransformWithinItsBound) {
    const auto f = fixture();
    const auto v = judge(f, device_records(f));
    EXPECT_EQ(v.failures, 0u) << (v.first_mismatches.empty() ? "" : v.first_mismatches[0].field + " " +
                                                                         v.first_mismatches[0].expected + " / " +
                                                                         v.first_mismatches[0].observed);
    EXPECT_EQ(v.errors.at("positions").count, 8u * 2 * 9);
}

TEST(PositionFetch, OneWrongComponentOfAnyVertexIsCaught) {
    const auto f = fixture();
    const auto clean = device_records(f);
    for (uint32_t ray = 0; ray < clean.positions.size(); ++ray)
        for (uint32_t slot : {probes::position_slot_candidate, probes::position_slot_committed})
            for (int k = 0; k < 9; ++k) {
                auto rec = clean;
                float& c = rec.positions[ray].slot[slot].vertices[k];
                const bool transformed = rec.positions[ray].slot[slot].geometry_index == 1;
                // Without a transform the check is exact: one ulp off fails. With one, a step past the
                // stated bound (its scale is a few ulps of the coordinates' magnitude, under 1e-5).
                c = transformed ? c + 1e-4f : std::nextafter(c, INFINITY);
                const auto v = judge(f, rec);
                ASSERT_EQ(v.failures, 1u) << "ray " << ray << " slot " << slot << " component " << k;
                EXPECT_EQ(v.failures_by_rule.count(compare::rule_fetched_positions), 1u);
                EXPECT_EQ(v.first_mismatches.at(0).stage, slot == probes::position_slot_committed ? "closest_hit" : "any_hit");
            }
}

TEST(PositionFetch, WorldSpaceVerticesOfTheMovedInstanceAreCaught) {
    const auto f = fixture();
    auto rec = device_records(f);
    for (auto& p : rec.positions)
        for (auto& s : p.slot)
            if (s.instance_id == 1)
                for (int k = 0; k < 3; ++k) s.vertices[3 * k + 1] += 20;  // the instance's translation
    const auto v = judge(f, rec);
    EXPECT_EQ(v.failures_by_rule.at(compare::rule_fetched_positions), 4u * 2 * 3);
}

TEST(PositionFetch, AnotherPrimitiveOrAMissingWriteIsCaught) {
    const auto f = fixture();
    const auto clean = device_records(f);
    {
        auto rec = clean;  // the neighbouring triangle's vertices, with its id: not the hit's
        auto& s = rec.positions[0].slot[probes::position_slot_committed];
        fill_slot(s, s.instance_id, s.geometry_index, 1 - s.primitive_id);
        const auto v = judge(f, rec);
        EXPECT_EQ(v.failures_by_rule.at(compare::rule_fetch_coverage), 1u);
        EXPECT_EQ(v.first_mismatches.at(0).field, "positions.primitive");
    }
    {
        auto rec = clean;  // an any-hit that did not write its positions
        rec.positions[1].slot[probes::position_slot_candidate] = probes::PositionSlot{};
        const auto v = judge(f, rec);
        EXPECT_EQ(v.failures_by_rule.at(compare::rule_fetch_coverage), 1u);
        EXPECT_EQ(v.first_mismatches.at(0).field, "positions.count");
    }
    {
        auto rec = clean;  // a miss that wrote positions
        rec.hits[2].outcome = probes::outcome_miss;
        const auto v = judge(f, rec);
        EXPECT_GE(v.failures_by_rule.at(compare::rule_fetch_coverage), 1u);
    }
}

TEST(PositionFetch, ToleranceIsZeroWithoutATransformAndBoundsEveryFp32Order) {
    const auto f = fixture();
    const auto& g = f.positions.blases.at(0);
    for (double t : g.at(0).tolerance) EXPECT_EQ(t, 0.0);
    for (double t : g.at(1).tolerance) EXPECT_GT(t, 0.0);
    // Every evaluation order of m0 x + m1 y + m2 z + m3 in fp32, with and without fused
    // multiply-adds, lies within the bound of the exact value.
    const float m[4] = {0.3f, -1.1f, 0.7f, 5.3f};
    for (const P3& v : quad) {
        const double p[3] = {v[0], v[1], v[2]};
        const double exact = double{m[0]} * p[0] + double{m[1]} * p[1] + double{m[2]} * p[2] + double{m[3]};
        const double tol = reference::transformed_tolerance(m, p);
        const float a = m[0] * v[0], b = m[1] * v[1], c = m[2] * v[2];
        const float orders[] = {((a + b) + c) + m[3], a + (b + (c + m[3])), (a + c) + (b + m[3]),
                                std::fma(m[2], v[2], std::fma(m[1], v[1], std::fma(m[0], v[0], m[3])))};
        for (float o : orders) EXPECT_LE(std::abs(double{o} - exact), tol);
    }
}

}  // namespace
}  // namespace asb
