// The reference with per-ray traceRayEXT arguments, raw ones included: each ray is traced with
// its own flags, cull mask, SBT offset, stride and miss index, masked to their widths.
#include <gtest/gtest.h>

#include "reference/reference.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;
using reference::ExpectedBatch;

ExpectedBatch trace(const scene::Scene& s, const scene::RayBatch& b) {
    reference::ReferenceScene ref(reference::initial_state(s));
    return ref.trace(b, {});
}

// One instance (mask 0x02, SBT offset 2) of a BLAS of two stacked triangles, geometry 1 nearer
// to rays from +z; 16 hit groups and 3 miss shaders.
scene::Scene two_layer_scene() {
    auto s = make_scene({{triangles({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {0, 1, 2}, model::geometry_flag::opaque),
                          triangles({{0, 0, 5}, {1, 0, 5}, {0, 1, 5}}, {0, 1, 2}, model::geometry_flag::opaque)}},
                        {instance(0, model::identity_3x4, 0, 0, 0x02, 2)});
    s.sbt.hit_groups.resize(16);
    s.sbt.miss_shaders = 3;
    return s;
}

// The argument sets below, ray k taking set k % 4.
scene::RayBatch per_ray_batch(size_t rays) {
    std::vector<scene::Ray> list(rays, ray({0.25f, 0.25f, 10}, {0, 0, -1}));
    auto b = batch(list);
    b.argument_sets = {
        {0, 0x102, 0x21, 0x13, 0x10001},                        // visible (low 8 bits 0x02); group 2 + 3 + 1
        {0, 0xFFFFFF01, 0, 1, 0x20002},                         // cull mask low 8 bits 0x01: invisible; miss 2
        {model::ray_flag::cull_front_facing_triangles, 0xFF, 0, 1, 1},  // the front face culled: miss 1
        {0, 0xFF, 0xF0, 0x10, 0},                                // offset 0, stride 0: group 2
    };
    for (size_t k = 0; k < rays; ++k) b.argument_of_ray.push_back(static_cast<uint32_t>(k % 4));
    return b;
}

TEST(ReferenceRayArguments, EachRayIsTracedWithItsOwnMaskedArguments) {
    const auto s = two_layer_scene();
    const auto b = per_ray_batch(9);
    const ExpectedBatch e = trace(s, b);
    ASSERT_EQ(e.arguments.size(), 4u);
    ASSERT_EQ(e.rays.size(), 9u);
    for (uint32_t k = 0; k < 9; ++k) {
        SCOPED_TRACE("ray " + std::to_string(k));
        const auto& r = e.rays[k];
        EXPECT_EQ(r.arguments, k % 4);
        EXPECT_FALSE(r.undefined);
        const auto acceptable = reference::acceptable(e, r);
        switch (k % 4) {
            case 0:
            case 3:
                ASSERT_EQ(acceptable.size(), 1u);
                EXPECT_FALSE(r.miss_allowed);
                EXPECT_EQ(e.candidates[acceptable[0]].geometry_index, 1u);
                EXPECT_EQ(e.candidates[acceptable[0]].hit_group, k % 4 == 0 ? 2u + 1u * 3u + 1u : 2u);
                break;
            case 1:
                EXPECT_TRUE(r.miss_allowed);
                EXPECT_TRUE(acceptable.empty());
                EXPECT_EQ(r.miss_shader, 2u);
                break;
            case 2:
                EXPECT_TRUE(r.miss_allowed);
                EXPECT_TRUE(acceptable.empty());
                EXPECT_EQ(r.miss_shader, 1u);
                break;
        }
    }
    // The argument sets as traced, unmasked, and what they make visible.
    EXPECT_EQ(e.arguments[1].cull_mask, 0xFFFFFF01u);
    EXPECT_TRUE(reference::visible(e.instances[0], e.arguments[0]));
    EXPECT_FALSE(reference::visible(e.instances[0], e.arguments[1]));
    EXPECT_EQ(e.arguments[2].flags, model::ray_flag::cull_front_facing_triangles);
}

TEST(ReferenceRayArguments, SameAsEachSetTracedAsAUniformBatch) {
    const auto s = two_layer_scene();
    const auto b = per_ray_batch(4);
    const ExpectedBatch e = trace(s, b);
    for (uint32_t k = 0; k < 4; ++k) {
        SCOPED_TRACE("set " + std::to_string(k));
        auto uniform = batch({b.rays[k]});
        const scene::RayArguments& a = b.argument_sets[k];
        uniform.flags = a.flags, uniform.cull_mask = a.cull_mask, uniform.sbt_offset = a.sbt_offset;
        uniform.sbt_stride = a.sbt_stride, uniform.miss_index = a.miss_index;
        const ExpectedBatch alone = trace(s, uniform);
        EXPECT_EQ(alone.rays[0].miss_allowed, e.rays[k].miss_allowed);
        EXPECT_EQ(alone.rays[0].miss_shader, e.rays[k].miss_shader);
        EXPECT_EQ(alone.rays[0].candidate_count, e.rays[k].candidate_count);
        const auto mine = reference::acceptable(e, e.rays[k]);
        const auto theirs = reference::acceptable(alone, alone.rays[0]);
        ASSERT_EQ(mine.size(), theirs.size());
        for (size_t i = 0; i < mine.size(); ++i)
            EXPECT_EQ(e.candidates[mine[i]].hit_group, alone.candidates[theirs[i]].hit_group);
    }
}

TEST(ReferenceRayArguments, MaskedIndexPastTheTableIsUndefined) {
    auto s = two_layer_scene();
    auto b = per_ray_batch(4);
    b.argument_sets[2].miss_index = 0x10003;  // low 16 bits 3: past the 3 miss shaders
    s.sbt.hit_groups.resize(6);               // set 0 reaches group 6
    const ExpectedBatch e = trace(s, b);
    EXPECT_TRUE(e.rays[0].undefined);
    EXPECT_FALSE(e.rays[1].undefined);
    EXPECT_TRUE(e.rays[2].undefined);
    EXPECT_FALSE(e.rays[3].undefined);
}

TEST(ReferenceRayArguments, CachedFormatKeepsTheArgumentsAndTheKeyTellsThemApart) {
    const auto s = two_layer_scene();
    const auto b = per_ray_batch(6);
    const ExpectedBatch e = trace(s, b);
    const ExpectedBatch back = reference::from_bytes(reference::to_bytes(e));
    ASSERT_EQ(back.arguments.size(), e.arguments.size());
    for (size_t k = 0; k < e.arguments.size(); ++k) {
        EXPECT_EQ(back.arguments[k].cull_mask, e.arguments[k].cull_mask);
        EXPECT_EQ(back.arguments[k].miss_index, e.arguments[k].miss_index);
        EXPECT_EQ(back.arguments[k].flags, e.arguments[k].flags);
    }
    for (size_t k = 0; k < e.rays.size(); ++k) EXPECT_EQ(back.rays[k].arguments, e.rays[k].arguments);
    EXPECT_EQ(back.instances[0].mask, 0x02u);
    // Another ray-to-set assignment is another reference result.
    auto other = b;
    std::swap(other.argument_of_ray[0], other.argument_of_ray[1]);
    const auto state = reference::initial_state(s);
    EXPECT_NE(reference::content_key(state, b, {}), reference::content_key(state, other, {}));
}

}  // namespace
}  // namespace asb
