// The comparator with per-ray traceRayEXT arguments: each ray is judged by its own flags, cull
// mask, SBT offset, stride and miss index; a record made with another ray's arguments fails.
#include <gtest/gtest.h>

#include <functional>
#include <set>

#include "compare/compare.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

struct PerRay {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
};

// One instance (mask 0x02, SBT offset 2) of a BLAS of two stacked triangles; 16 hit groups and
// 3 miss shaders. Ray k takes argument set k % 4: 0 hits group 6 (raw offset and stride), 1 misses
// by its cull mask into miss shader 2, 2 misses by face culling into miss shader 1, 3 hits group 2.
PerRay per_ray_fixture() {
    PerRay f;
    f.scene = make_scene(
        {{triangles({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {0, 1, 2}, model::geometry_flag::opaque),
          triangles({{0, 0, 5}, {1, 0, 5}, {0, 1, 5}}, {0, 1, 2}, model::geometry_flag::opaque)}},
        {instance(0, model::identity_3x4, 0, 0, 0x02, 2)});
    f.scene.sbt.hit_groups.resize(16);
    f.scene.sbt.miss_shaders = 3;
    f.batch = batch(std::vector<scene::Ray>(8, ray({0.25f, 0.25f, 10}, {0, 0, -1})));
    f.batch.argument_sets = {{0, 0x102, 0x21, 0x13, 0x10000},
                             {0, 0xFFFFFF01, 0, 1, 0x20002},
                             {model::ray_flag::cull_front_facing_triangles, 0xFF, 0, 1, 1},
                             {0, 0xFF, 0xF0, 0x10, 0}};
    for (uint32_t k = 0; k < 8; ++k) f.batch.argument_of_ray.push_back(k % 4);
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    return f;
}

probes::BatchRecords perfect(const PerRay& f) {
    auto rec = perfect_records(f.expected, f.batch);
    rec.cull_mask_recorded = true;
    return rec;
}

std::set<std::string> failed_rules(const compare::BatchVerdict& v, uint32_t ray) {
    std::set<std::string> rules;
    for (const auto& m : v.first_mismatches)
        if (m.ray == ray && m.severity == compare::Severity::failure) rules.insert(m.rule);
    return rules;
}

probes::StageBuiltins& stage(probes::BatchRecords& rec, uint32_t ray, probes::Stage s) {
    return rec.builtins[ray].stage[static_cast<int>(s)];
}

TEST(CompareRayArguments, PerfectRecordsOfPerRayArgumentsPass) {
    const PerRay f = per_ray_fixture();
    const auto v = compare::compare_batch(f.expected, f.batch, perfect(f));
    EXPECT_EQ(v.failures, 0u);
    EXPECT_EQ(v.warnings, 0u);
    EXPECT_EQ(v.rays_checked, 8u);
    EXPECT_EQ(v.hits_observed, 4u);
}

TEST(CompareRayArguments, ARecordMadeWithAnotherRaysArgumentFails) {
    const PerRay f = per_ray_fixture();
    struct Case {
        const char* what;
        uint32_t ray;
        std::string rule;
        std::function<void(probes::BatchRecords&)> tamper;
    };
    const std::vector<Case> cases = {
        {"hit group of set 3's offset and stride", 4, "R5.6 SBT hit group",
         [](auto& r) { r.hits[4].hit_group = 2; }},
        {"miss shader of set 2's miss index", 5, "R5.6 SBT miss index",
         [](auto& r) { r.hits[5].miss_shader = 1; }},
        {"gl_CullMaskEXT of set 0's cull mask", 1, "R6 CullMask",
         [](auto& r) { stage(r, 1, probes::Stage::miss).cull_mask = 0x02; }},
        {"gl_CullMaskEXT left 0 where maintenance1's probe ran", 1, "R6 CullMask",
         [](auto& r) { stage(r, 1, probes::Stage::miss).cull_mask = 0; }},
        {"gl_IncomingRayFlagsEXT of set 0's flags", 2, "R6 IncomingRayFlags",
         [](auto& r) { stage(r, 2, probes::Stage::miss).incoming_flags = 0; }},
        {"a hit where the ray's own cull mask hides the instance", 1, "R3 instance mask",
         [](auto& r) { r.hits[1] = r.hits[0]; }},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.what);
        auto rec = perfect(f);
        c.tamper(rec);
        const auto v = compare::compare_batch(f.expected, f.batch, rec);
        EXPECT_GT(v.failures, 0u);
        EXPECT_TRUE(failed_rules(v, c.ray).count(c.rule)) << "ray " << c.ray;
        for (uint32_t other = 0; other < 8; ++other)
            if (other != c.ray) EXPECT_TRUE(failed_rules(v, other).empty()) << "ray " << other;
    }
}

TEST(CompareRayArguments, CullMaskIsJudgedByItsLow8Bits) {
    const PerRay f = per_ray_fixture();
    auto rec = perfect(f);
    // The upper 24 bits of gl_CullMaskEXT must be zero (GLSL_EXT_ray_cull_mask): a warning.
    stage(rec, 0, probes::Stage::closest_hit).cull_mask = 0x102;
    auto v = compare::compare_batch(f.expected, f.batch, rec);
    EXPECT_EQ(v.failures, 0u);
    EXPECT_EQ(v.warnings_by_rule["R6 CullMask upper bits"], 1u);
    // Without maintenance1's probe the field stays 0 and is not judged.
    rec = perfect(f);
    rec.cull_mask_recorded = false;
    for (uint32_t k = 0; k < 8; ++k)
        for (auto& s : rec.builtins[k].stage) s.cull_mask = 0;
    v = compare::compare_batch(f.expected, f.batch, rec);
    EXPECT_EQ(v.failures, 0u);
}

TEST(CompareRayArguments, ReproduceStringNamesTheRaysOwnArguments) {
    const PerRay f = per_ray_fixture();
    const std::string s = compare::reproduce_string(f.batch, 1);
    EXPECT_NE(s.find("cull_mask=0xffffff01"), std::string::npos) << s;
    EXPECT_NE(s.find("miss_index=131074"), std::string::npos) << s;
}

}  // namespace
}  // namespace asb
