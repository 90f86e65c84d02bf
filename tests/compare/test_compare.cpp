#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <set>

#include "compare/compare.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

struct Fixture {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
};

// Two grid instances (custom indices 3 and 5), a box-AABB instance, a sphere-AABB instance and a
// flipped-facing grid instance; rays shot down from z = 10 at seeded random points of each.
Fixture mutation_fixture(uint32_t flags = 0, uint32_t cull_mask = 0x0F) {
    Fixture f;
    std::vector<std::array<float, 6>> boxes, spheres;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            boxes.push_back({4.0f * i, 4.0f * j, -1, 4.0f * i + 3, 4.0f * j + 3, 1});
            spheres.push_back({4.0f * i, 4.0f * j, -2, 4.0f * i + 3, 4.0f * j + 3, 2});
        }
    f.scene = make_scene({{grid(16, 16, 16.0f)},
                          {aabbs(boxes, model::AabbShape::box)},
                          {aabbs(spheres, model::AabbShape::sphere, 0)}},
                         {instance(0, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, 3, 0, 0x1),
                          instance(0, {1, 0, 0, 40, 0, 1, 0, 0, 0, 0, 1, 0}, 5, 0, 0x2),
                          instance(1, {1, 0, 0, 80, 0, 1, 0, 0, 0, 0, 1, 0}, 7, 0, 0x4, 1),
                          instance(2, {0.5f, 0, 0, 120, 0, 0.5f, 0, 0, 0, 0, 0.5f, 0}, 9, 0, 0x8, 2),
                          instance(0, {1, 0, 0, 0, 0, 1, 0, 40, 0, 0, 1, 0}, 11,
                                   model::instance_flag::triangle_flip_facing, 0x10)});
    f.scene.sbt.hit_groups = {model::HitGroup{true, false, model::AnyHitAction::accept, false},
                              model::HitGroup{true, false, model::AnyHitAction::accept, true},
                              model::HitGroup{true, true, model::AnyHitAction::ignore_even_primitives, true}};
    f.scene.sbt.miss_shaders = 3;
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(0.05f, 15.95f), u8(0.05f, 7.95f);
    std::vector<scene::Ray> rays;
    for (int i = 0; i < 400; ++i) {
        const int target = i % 5;
        const float x = target == 3 ? 120 + u8(rng) : 40.0f * target + u(rng);
        const float y = target == 4 ? 40 + u(rng) : (target == 3 ? u8(rng) : u(rng));
        rays.push_back(ray({target == 4 ? u(rng) : x, y, 10}, {0, 0, -1}, 0.0f, 100.0f));
    }
    rays.push_back(ray({1, 1, 10}, {0, 0, -1}, 0.0f, 100.0f));
    rays.push_back(ray({500, 500, 10}, {0, 0, -1}, 0.0f, 100.0f));  // certain miss
    f.batch = batch(rays, flags);
    f.batch.cull_mask = cull_mask;
    f.batch.miss_index = 2;
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    return f;
}

compare::BatchVerdict judge(const Fixture& f, const probes::BatchRecords& r, compare::CompareOptions o = {}) {
    return compare::compare_batch(f.expected, f.batch, r, o);
}

std::string summary(const compare::BatchVerdict& v) {
    std::string s;
    for (const auto& [rule, n] : v.failures_by_rule) s += rule + ": " + std::to_string(n) + "\n";
    for (size_t i = 0; i < std::min<size_t>(v.first_mismatches.size(), 5); ++i)
        s += v.first_mismatches[i].rule + " " + v.first_mismatches[i].field + " expected " +
             v.first_mismatches[i].expected + " observed " + v.first_mismatches[i].observed + "\n";
    return s;
}

TEST(Compare, PerfectRecordsPass) {
    for (uint32_t flags :
         {0u, model::ray_flag::cull_back_facing_triangles, model::ray_flag::skip_closest_hit_shader,
          model::ray_flag::terminate_on_first_hit, model::ray_flag::no_opaque}) {
        Fixture f = mutation_fixture(flags, 0x1F);
        auto v = judge(f, perfect_records(f.expected, f.batch));
        EXPECT_EQ(v.failures, 0u) << "flags " << flags << "\n" << summary(v);
        EXPECT_EQ(v.rays_checked, f.batch.rays.size());
        EXPECT_GT(v.hits_expected, 200u);
        if (!(flags & model::ray_flag::skip_closest_hit_shader)) {
            EXPECT_GT(v.hits_observed, 200u);
            EXPECT_GT(v.errors["t"].count, 200u);
        }
    }
}

struct Mutation {
    std::string name;
    std::string rule;  // a rule that must be among the failures
    std::function<bool(const Fixture&, uint32_t, probes::HitRecord&)>
        apply;  // false: not applicable to this ray
};

bool is_hit(const probes::HitRecord& h) {
    return h.outcome == probes::outcome_closest_hit;
}

TEST(Compare, EveryMutationOfPerfectRecordsIsCaught) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const Fixture culled = mutation_fixture(model::ray_flag::cull_back_facing_triangles, 0x1F);
    const std::vector<Mutation> mutations = {
        {"primitive id off by one", "R5.5 closest hit",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return is_hit(h) && (++h.primitive_id, true);
         }},
        {"swapped barycentrics", "R2.5 barycentrics",
         [](const Fixture& fx, uint32_t ray, probes::HitRecord& h) {
             if (!is_hit(h) ||
                 fx.expected.candidates[reference::acceptable(fx.expected, fx.expected.rays[ray])[0]].is_aabb)
                 return false;
             std::swap(h.barycentrics[0], h.barycentrics[1]);
             return true;
         }},
        {"t scaled by 1 + 1e-4", "R1.2 hit t",
         [](const Fixture& fx, uint32_t ray, probes::HitRecord& h) {
             // Near-tangent sphere hits are ill-conditioned in fp32: their T_t exceeds 1e-4 t by design.
             for (uint32_t a : reference::acceptable(fx.expected, fx.expected.rays[ray]))
                 if (fx.expected.candidates[a].t_tol > 0.5e-4 * fx.expected.candidates[a].t) return false;
             return is_hit(h) && (h.t *= 1.0001f, true);
         }},
        {"wrong instance", "R3 instance mask",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return is_hit(h) && (h.instance_id = 4, true);
         }},
        {"a missed hit", "R5.5 miss",
         [](const Fixture& fx, uint32_t ray, probes::HitRecord& h) {
             if (!is_hit(h) || fx.expected.rays[ray].miss_allowed) return false;
             h = probes::HitRecord{};
             h.outcome = probes::outcome_miss;
             h.miss_invocations = 1;
             h.miss_shader = 2;
             return true;
         }},
        {"wrong hit kind", "R2.3 hit kind",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             if (!is_hit(h)) return false;
             h.hit_kind = h.hit_kind == 0xFE ? 0xFF : (h.hit_kind == 0xFF ? 0xFE : (h.hit_kind + 1) % 7);
             return true;
         }},
        {"wrong custom index", "R6 InstanceCustomIndex",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return is_hit(h) && (h.custom_index += 1, true);
         }},
        {"wrong miss shader", "R5.6 SBT miss index",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return h.outcome == probes::outcome_miss && (h.miss_shader = 1, true);
         }},
        {"wrong hit group", "R5.6 SBT hit group",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return is_hit(h) && (h.hit_group ^= 1, true);
         }},
        {"two closest-hit invocations", "R5.5 exactly one closest-hit or miss",
         [](const Fixture&, uint32_t, probes::HitRecord& h) {
             return is_hit(h) && (h.closest_hit_invocations = 2, true);
         }},
    };
    const auto clean = perfect_records(f.expected, f.batch);
    ASSERT_EQ(judge(f, clean).failures, 0u) << summary(judge(f, clean));
    for (const auto& m : mutations) {
        auto rec = clean;
        uint32_t applied = 0;
        for (uint32_t i = 0; i < rec.hits.size(); ++i) applied += m.apply(f, i, rec.hits[i]) ? 1 : 0;
        ASSERT_GT(applied, 0u) << m.name;
        const auto v = judge(f, rec);
        EXPECT_GT(v.failures, 0u) << m.name;
        EXPECT_GT(v.failures_by_rule.count(m.rule), 0u) << m.name << "\n" << summary(v);
        // Every mutated ray is caught, not just some.
        std::set<uint32_t> failing;
        for (const auto& mm : compare::compare_batch(f.expected, f.batch, rec,
                                                     {.max_mismatching_rays = 100000, .strict = std::nullopt})
                                  .first_mismatches)
            if (mm.severity == compare::Severity::failure) failing.insert(mm.ray);
        EXPECT_EQ(failing.size(), applied) << m.name;
        if (failing.size() != applied)
            for (uint32_t i = 0; i < rec.hits.size(); ++i)
                if (is_hit(rec.hits[i]) && !failing.count(i)) {
                    const auto& c =
                        f.expected.candidates[reference::acceptable(f.expected, f.expected.rays[i])[0]];
                    ADD_FAILURE() << "uncaught ray " << i << " aabb " << int(c.is_aabb) << " t " << c.t
                                  << " tol " << c.t_tol << " inst " << c.instance_id;
                    break;
                }
    }
    // A hit on a back-face culled triangle (flipped instance, CullBackFacingTriangles).
    auto rec = perfect_records(culled.expected, culled.batch);
    ASSERT_EQ(judge(culled, rec).failures, 0u) << summary(judge(culled, rec));
    uint32_t applied = 0;
    for (const auto& er : culled.expected.rays) {
        for (uint32_t k = 0; k < er.candidate_count; ++k) {
            const auto& c = culled.expected.candidates[er.first_candidate + k];
            if (c.dropped != reference::DropReason::face_culled || !c.certain) continue;
            auto& h = rec.hits[er.ray];
            h = probes::HitRecord{};
            h.outcome = probes::outcome_closest_hit;
            h.closest_hit_invocations = 1;
            h.t = static_cast<float>(c.t);
            h.instance_id = c.instance_id, h.geometry_index = c.geometry_index,
            h.primitive_id = c.primitive_id;
            h.custom_index = culled.expected.instances[c.instance_id].custom_index;
            h.hit_kind = 0xFF;
            h.hit_group = c.hit_group;
            ++applied;
            break;
        }
    }
    ASSERT_GT(applied, 10u);
    auto v = judge(culled, rec);
    EXPECT_EQ(v.failures_by_rule["R5.3 face culling"], applied) << summary(v);
}

TEST(Compare, BuiltinAndLogMutationsAreCaught) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const auto clean = perfect_records(f.expected, f.batch);
    ASSERT_EQ(judge(f, clean).failures, 0u);
    auto hit_ray = [&]() -> uint32_t {
        for (const auto& er : f.expected.rays)
            if (!er.miss_allowed && clean.hits[er.ray].outcome == probes::outcome_closest_hit) return er.ray;
        return 0;
    }();
    struct Case {
        const char* rule;
        std::function<void(probes::BatchRecords&)> apply;
    };
    const int chit = static_cast<int>(probes::Stage::closest_hit);
    const std::vector<Case> cases = {
        {"R1.4 WorldRayOrigin", [&](auto& r) { r.builtins[hit_ray].stage[chit].world_origin[0] += 1e-6f; }},
        {"R1.4 object ray", [&](auto& r) { r.builtins[hit_ray].stage[chit].object_origin[1] += 1e-3f; }},
        {"R1.4 WorldToObject", [&](auto& r) { r.builtins[hit_ray].stage[chit].world_to_object[9] += 1e-3f; }},
        {"R1.4 ObjectToWorld3x4",
         [&](auto& r) { r.builtins[hit_ray].stage[chit].object_to_world_3x4[3] += 1e-3f; }},
        {"R6 IncomingRayFlags", [&](auto& r) { r.builtins[hit_ray].stage[chit].incoming_flags |= 0x1000; }},
        {"R6 CullMask", [&](auto& r) { r.builtins[hit_ray].stage[chit].cull_mask = 0xFF; }},
        {"R6 LaunchId", [&](auto& r) { r.builtins[hit_ray].stage[0].launch_id[0] += 1; }},
        {"R6 RayTmax (alias of HitT)", [&](auto& r) { r.builtins[hit_ray].stage[chit].tmax = 1e30f; }},
        {"R6 miss RayTmax",
         [&](auto& r) {
             r.builtins[f.batch.rays.size() - 1].stage[static_cast<int>(probes::Stage::miss)].tmax = 99.0f;
         }},
        {"R4 intersection MUST NOT",
         [&](auto& r) {
             auto& log = r.logs[hit_ray];
             log.append(probes::LogEntry{probes::log_kind_intersection << 24, 0, 1, -1.0f}, r.log_capacity);
         }},
        {"R5.4 any-hit MUST NOT",
         [&](auto& r) {
             auto& log = r.logs[hit_ray];
             log.append(probes::LogEntry{probes::log_kind_any_hit << 24, 0, 3, 10.0f}, r.log_capacity);
         }},
    };
    for (const auto& c : cases) {
        auto rec = clean;
        c.apply(rec);
        const auto v = judge(f, rec);
        EXPECT_GT(v.failures_by_rule.count(c.rule), 0u) << c.rule << "\n" << summary(v);
    }
    // The intersection MUST set: drop every logged intersection of the AABB rays.
    auto rec = clean;
    uint32_t dropped = 0;
    for (auto& log : rec.logs)
        dropped += log.keep_only([](const probes::LogEntry& e) { return e.kind_and_geometry >> 24 != probes::log_kind_intersection; });
    ASSERT_GT(dropped, 0u);
    EXPECT_GT(judge(f, rec).failures_by_rule["R4 intersection MUST"], 0u);
    // Any-hit MUST: the sphere group ignores even primitives; drop the logged any-hits.
    rec = clean;
    dropped = 0;
    for (auto& log : rec.logs)
        dropped += log.keep_only([](const probes::LogEntry& e) { return e.kind_and_geometry >> 24 != probes::log_kind_any_hit; });
    ASSERT_GT(dropped, 0u);
    EXPECT_GT(judge(f, rec).failures_by_rule["R5.4 any-hit MUST"], 0u);
}

// A 3D launch (R6.3): ray x + y * width + z * width * height sees that launch id in every stage.
TEST(Compare, ThreeDimensionalLaunch) {
    Fixture f = mutation_fixture(0, 0x0F);
    ASSERT_EQ(f.batch.rays.size(), 402u);
    f.batch.launch_width = 67, f.batch.launch_height = 3, f.batch.launch_depth = 2;
    const auto clean = perfect_records(f.expected, f.batch);
    ASSERT_EQ(clean.builtins[300].stage[0].launch_id[2], 1u);  // 300 = 66 + 1 * 67 + 1 * 201
    ASSERT_EQ(clean.builtins[300].stage[0].launch_id[1], 1u);
    EXPECT_EQ(judge(f, clean).failures, 0u) << summary(judge(f, clean));
    auto rec = clean;
    rec.builtins[300].stage[0].launch_id[2] = 0;  // the 2D index of the same ray
    EXPECT_GT(judge(f, rec).failures_by_rule["R6 LaunchId"], 0u);
    rec = clean;
    rec.builtins[5].stage[0].launch_size[2] = 1;
    EXPECT_GT(judge(f, rec).failures_by_rule["R6 LaunchSize"], 0u);
}

// A zero-sized launch (R6.3) writes nothing: records left as cleared pass, any written one fails.
TEST(Compare, ZeroSizedLaunchWritesNothing) {
    Fixture f = mutation_fixture(0, 0x0F);
    f.batch.launch_width = 0, f.batch.launch_height = 6, f.batch.launch_depth = 67;
    probes::BatchRecords untouched;
    untouched.hits.assign(f.batch.rays.size(), probes::HitRecord{});
    untouched.builtins.assign(f.batch.rays.size(), probes::BuiltinsRecord{});
    untouched.logs.assign(f.batch.rays.size(), probes::InvocationLog{});
    auto v = judge(f, untouched);
    EXPECT_EQ(v.failures, 0u) << summary(v);
    EXPECT_EQ(v.rays_checked, f.batch.rays.size());
    // What a driver that traced the rays anyway would have written.
    // (every hit record and raygen block is written; logs only of rays with any-hit or intersection).
    EXPECT_GE(judge(f, perfect_records(f.expected, f.batch)).failures_by_rule["R6 zero-sized launch"],
              2 * f.batch.rays.size());
    for (int part = 0; part < 3; ++part) {
        auto rec = untouched;
        if (part == 0) rec.hits[7].miss_invocations = 1;
        if (part == 1) rec.builtins[7].stage[0].invocations = 1;
        if (part == 2) rec.logs[7].count = 1;
        v = judge(f, rec);
        EXPECT_EQ(v.failures_by_rule["R6 zero-sized launch"], 1u) << part;
        ASSERT_FALSE(v.first_mismatches.empty());
        EXPECT_EQ(v.first_mismatches[0].ray, 7u);
    }
}

TEST(Compare, SkipClosestHitAndUndefinedRays) {
    Fixture f = mutation_fixture(model::ray_flag::skip_closest_hit_shader, 0x0F);
    auto rec = perfect_records(f.expected, f.batch);
    uint32_t unwritten = 0;
    for (const auto& h : rec.hits) unwritten += h.outcome == probes::outcome_unwritten;
    EXPECT_GT(unwritten, 200u);
    EXPECT_EQ(judge(f, rec).failures, 0u);
    // A closest-hit that ran despite SkipClosestHitShader.
    for (auto& h : rec.hits)
        if (h.outcome == probes::outcome_unwritten) {
            h.outcome = probes::outcome_closest_hit;
            h.closest_hit_invocations = 1;
            break;
        }
    EXPECT_EQ(judge(f, rec).failures_by_rule["R5.5 SkipClosestHitShader"], 1u);
    // NaN origin and negative tmin are skipped and counted, whatever the record says.
    scene::Scene s = make_scene({{grid(2, 2, 2.0f)}}, {instance(0)});
    auto b = batch({ray({NAN, 0, 1}, {0, 0, -1}), ray({0.3f, 0.6f, 1}, {0, 0, -1}, -1.0f),
                    ray({0.3f, 0.6f, 1}, {0, 0, -1})});
    reference::ReferenceScene ref(reference::initial_state(s));
    auto e = ref.trace(b, {});
    auto r = perfect_records(e, b);
    r.hits[0].outcome = 77;
    const auto v = compare::compare_batch(e, b, r, {});
    EXPECT_EQ(v.rays_skipped_undefined, 2u);
    EXPECT_EQ(v.rays_checked, 1u);
    EXPECT_EQ(v.failures, 0u);
}

TEST(Compare, WatertightnessIsAWarningUnlessStrict) {
    auto quad = triangles({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3},
                          model::geometry_flag::no_duplicate_any_hit);
    scene::Scene s = make_scene({{quad}}, {instance(0)});
    s.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::accept, false}};
    auto b = batch({ray({0.5f, 0.5f, 1}, {0, 0, -1})});
    reference::ReferenceScene ref(reference::initial_state(s));
    auto e = ref.trace(b, {});
    auto miss = perfect_records(e, b);
    miss.hits[0] = probes::HitRecord{};
    miss.hits[0].outcome = probes::outcome_miss;
    miss.hits[0].miss_invocations = 1;
    miss.logs[0] = probes::InvocationLog{};
    miss.builtins[0].stage[static_cast<int>(probes::Stage::closest_hit)] = {};
    miss.builtins[0].stage[static_cast<int>(probes::Stage::any_hit)] = {};
    auto v = compare::compare_batch(e, b, miss, {});
    EXPECT_EQ(v.failures, 0u) << summary(v);
    EXPECT_EQ(v.watertight_violations, 1u);
    EXPECT_EQ(v.warnings, 1u);
    auto strict = compare::compare_batch(e, b, miss, {.max_mismatching_rays = 20, .strict = true});
    EXPECT_EQ(strict.failures_by_rule["R2.1 watertightness"], 1u);
    // A double hit on the shared edge (both triangles' any-hit logged): a watertight violation.
    auto twice = perfect_records(e, b);
    auto& log = twice.logs[0];
    log = probes::InvocationLog{};
    log.append(probes::LogEntry{probes::log_kind_any_hit << 24, 0, 0, 1.0f}, twice.log_capacity);
    log.append(probes::LogEntry{probes::log_kind_any_hit << 24, 0, 1, 1.0f}, twice.log_capacity);
    twice.hits[0].any_hit_invocations = 2;
    auto w = compare::compare_batch(e, b, twice, {});
    EXPECT_EQ(w.watertight_violations, 1u) << summary(w);
    EXPECT_EQ(w.failures, 0u) << summary(w);
    // The same primitive twice with NO_DUPLICATE_ANY_HIT: a failure.
    log.entries[1].primitive_id = 0;
    auto d = compare::compare_batch(e, b, twice, {});
    EXPECT_EQ(d.failures_by_rule["R5.3 NO_DUPLICATE_ANY_HIT"], 1u) << summary(d);
}

TEST(Compare, MismatchReportsAndStatistics) {
    const Fixture f = mutation_fixture(0, 0x0F);
    auto rec = perfect_records(f.expected, f.batch);
    for (auto& h : rec.hits)
        if (is_hit(h)) h.primitive_id += 1000;
    const auto v = judge(f, rec, {.max_mismatching_rays = 3, .strict = std::nullopt});
    std::set<uint32_t> rays;
    for (const auto& m : v.first_mismatches) rays.insert(m.ray);
    EXPECT_EQ(rays.size(), 3u);
    const auto& m = v.first_mismatches.front();
    EXPECT_EQ(m.rule, "R6 PrimitiveId range");
    EXPECT_NE(m.reproduce.find("origin=("), std::string::npos);
    EXPECT_NE(m.reproduce.find("miss_index=2"), std::string::npos);
    EXPECT_NE(m.reproduce.find("cull_mask=0xf"), std::string::npos);
    char origin[64];
    std::snprintf(origin, sizeof origin, "origin=(%.9g, ", f.batch.rays[m.ray].origin[0]);
    EXPECT_NE(m.reproduce.find(origin), std::string::npos) << m.reproduce;
    const auto clean = judge(f, perfect_records(f.expected, f.batch));
    const auto& t = clean.errors.at("t");
    EXPECT_GT(t.count, 0u);
    EXPECT_LE(t.max_ulps, 1.0);  // the synthesized t is the fp32 rounding of the reference t
    EXPECT_LE(t.p50_ulps, t.p99_ulps);
    EXPECT_GT(clean.errors.at("object_origin").count, 0u);
}

}  // namespace
}  // namespace asb

namespace asb {
namespace {

TEST(Compare, InactiveAndSampledRays) {
    // Primitive 0 is inactive (NaN x); a record claiming it is named by rule R3.
    std::vector<testing::P3> v = {{NAN, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {2, 1, 0}};
    scene::Scene s =
        testing::make_scene({{testing::triangles(v, {})}}, {testing::instance(0), testing::instance(-1)});
    std::vector<scene::Ray> rays;
    for (int i = 0; i < 200; ++i) rays.push_back(testing::ray({2.1f + 0.001f * i, 0.3f, 1}, {0, 0, -1}));
    auto b = testing::batch(rays);
    reference::ReferenceScene ref(reference::initial_state(s));
    reference::TraceOptions opt;
    opt.sample = 50;
    const auto e = ref.trace(b, opt);
    auto rec = testing::perfect_records(e, b);
    auto v0 = compare::compare_batch(e, b, rec, {});
    EXPECT_EQ(v0.rays_checked, 50u);
    EXPECT_EQ(v0.rays, 200u);
    EXPECT_EQ(v0.failures, 0u);
    const uint32_t ray = e.rays[0].ray;
    rec.hits[ray].primitive_id = 0;
    EXPECT_EQ(compare::compare_batch(e, b, rec, {}).failures_by_rule["R3 inactive"], 1u);
    rec.hits[ray].primitive_id = 1;
    rec.hits[ray].instance_id = 1;
    EXPECT_EQ(compare::compare_batch(e, b, rec, {}).failures_by_rule["R3 inactive instance"], 1u);
}

}  // namespace
}  // namespace asb

// ---- Each tolerance at its bound (scripts/mutation-test: a tolerance scaled up or down) ----
namespace asb {
namespace {

using testing::perfect_records;

// One value the comparator judges with a tolerance: where it is in the records of a ray, the
// value the reference expects and its tolerance (nullptr: the ray has no such value).
struct Toleranced {
    float* value = nullptr;
    float* alias = nullptr;  // RayTmax, kept bit-equal to a perturbed HitT
    double expected = 0, tol = 0;
};
struct ToleranceField {
    const char* stage;
    const char* field;
    std::function<Toleranced(const Fixture&, probes::BatchRecords&, const reference::ExpectedRay&)> at;
};

// The candidate a record's ids name, when no other candidate of the ray has the same ids.
const reference::Candidate* sole_candidate(const Fixture& f, const reference::ExpectedRay& er, uint32_t inst,
                                           uint32_t geo, uint32_t prim) {
    const reference::Candidate* found = nullptr;
    for (uint32_t k = 0; k < er.candidate_count; ++k) {
        const auto& c = f.expected.candidates[er.first_candidate + k];
        if (c.instance_id != inst || c.geometry_index != geo || c.primitive_id != prim) continue;
        if (found) return nullptr;
        found = &c;
    }
    return found;
}

probes::StageBuiltins& stage_of(probes::BatchRecords& r, uint32_t ray, probes::Stage s) {
    return r.builtins[ray].stage[static_cast<int>(s)];
}

std::vector<ToleranceField> toleranced_fields() {
    using S = probes::Stage;
    auto hit_t = [](S stage) {
        return [stage](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
            auto& s = stage_of(r, er.ray, stage);
            const auto* c = s.invocations == 1
                                ? sole_candidate(f, er, s.instance_id, s.geometry_index, s.primitive_id)
                                : nullptr;
            return c ? Toleranced{&s.hit_t, &s.tmax, c->t, c->t_tol} : Toleranced{};
        };
    };
    auto matrix = [](S stage, bool o2w, bool three_by_four) {
        return [=](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
            auto& s = stage_of(r, er.ray, stage);
            if (s.invocations != 1 || s.instance_id >= f.expected.instances.size()) return Toleranced{};
            const auto& ei = f.expected.instances[s.instance_id];
            // Row 0, column 3 (the translation) and row 1, column 1 (the linear part), alternately.
            const int row = er.ray % 2 ? 0 : 1, col = er.ray % 2 ? 3 : 1;
            float* m = o2w ? (three_by_four ? s.object_to_world_3x4 : s.object_to_world)
                           : (three_by_four ? s.world_to_object_3x4 : s.world_to_object);
            float* v = three_by_four ? &m[row * 4 + col] : &m[col * 3 + row];
            return o2w ? Toleranced{v, nullptr, ei.o2w[4 * row + col], ei.o2w_tol}
                       : Toleranced{v, nullptr, ei.w2o[4 * row + col], ei.w2o_tol[4 * row + col]};
        };
    };
    auto object_ray = [](bool origin) {
        return [=](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
            auto& s = stage_of(r, er.ray, S::closest_hit);
            if (s.invocations != 1 || s.instance_id >= f.expected.instances.size()) return Toleranced{};
            const auto o = reference::object_ray(f.expected.instances[s.instance_id], f.batch.rays[er.ray]);
            const int a = static_cast<int>(er.ray % 3);
            return origin ? Toleranced{&s.object_origin[a], nullptr, o.origin[a], o.origin_tol}
                          : Toleranced{&s.object_direction[a], nullptr, o.direction[a], o.direction_tol};
        };
    };
    return {
        {"closest_hit", "t",
         [](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
             auto& h = r.hits[er.ray];
             const auto* c = is_hit(h) ? sole_candidate(f, er, h.instance_id, h.geometry_index, h.primitive_id)
                                       : nullptr;
             return c ? Toleranced{&h.t, nullptr, c->t, c->t_tol} : Toleranced{};
         }},
        {"closest_hit", "hit_t", hit_t(S::closest_hit)},
        {"any_hit", "hit_t", hit_t(S::any_hit)},
        {"any_hit", "log_t",
         [](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
             auto& log = r.logs[er.ray];
             for (uint32_t i = 0; i < log.entries.size(); ++i) {
                 auto& e = log.entries[i];
                 if (e.kind_and_geometry >> 24 != probes::log_kind_any_hit) continue;
                 const auto* c = sole_candidate(f, er, e.instance_id, e.kind_and_geometry & 0xFFFFFF, e.primitive_id);
                 return c ? Toleranced{&e.t, nullptr, c->t, c->t_tol} : Toleranced{};
             }
             return Toleranced{};
         }},
        {"closest_hit", "barycentrics",
         [](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
             auto& h = r.hits[er.ray];
             const auto* c = is_hit(h) ? sole_candidate(f, er, h.instance_id, h.geometry_index, h.primitive_id)
                                       : nullptr;
             if (!c || c->is_aabb) return Toleranced{};
             const int a = static_cast<int>(er.ray % 2);  // u and v alternately
             return Toleranced{&h.barycentrics[a], nullptr, c->attr[a], c->attr_tol};
         }},
        {"closest_hit", "attributes",
         [](const Fixture& f, probes::BatchRecords& r, const reference::ExpectedRay& er) {
             auto& h = r.hits[er.ray];
             const auto* c = is_hit(h) ? sole_candidate(f, er, h.instance_id, h.geometry_index, h.primitive_id)
                                       : nullptr;
             if (!c || !c->is_aabb || c->attr_tol >= 1) return Toleranced{};  // tied box faces: unchecked
             const int a = static_cast<int>(er.ray % 2);
             return Toleranced{&h.barycentrics[a], nullptr, c->attr[a], c->attr_tol};
         }},
        {"closest_hit", "object_origin", object_ray(true)},
        {"closest_hit", "object_direction", object_ray(false)},
        {"closest_hit", "object_to_world", matrix(S::closest_hit, true, false)},
        {"closest_hit", "object_to_world_3x4", matrix(S::closest_hit, true, true)},
        {"closest_hit", "world_to_object", matrix(S::closest_hit, false, false)},
        {"closest_hit", "world_to_object_3x4", matrix(S::closest_hit, false, true)},
        {"any_hit", "world_to_object", matrix(S::any_hit, false, false)},
    };
}

// Moves every applicable value of the field to expected + sign * factor * tol (the sign towards
// the interior of [0, 1] for attributes); keeps the rays where the fp32 value lands clearly on the
// intended side of the bound (within 0.9 tol, or beyond 1.1 tol). Returns those rays.
std::set<uint32_t> perturb(const Fixture& f, probes::BatchRecords& rec, const ToleranceField& field,
                           double factor, bool relative_1e4 = false) {
    std::set<uint32_t> applied;
    for (const auto& er : f.expected.rays) {
        const Toleranced at = field.at(f, rec, er);
        if (!at.value || !(at.tol > 0)) continue;
        const double sign = at.expected > 0.5 ? -1 : 1;
        const double offset = relative_1e4 ? 1e-4 * std::abs(at.expected) : factor * at.tol;
        const float moved = static_cast<float>(at.expected + sign * offset);
        const double error = std::abs(double{moved} - at.expected);
        const bool inside = error <= 0.9 * at.tol, outside = error >= 1.1 * at.tol;
        if ((relative_1e4 || factor > 1) ? !outside : !inside) continue;
        *at.value = moved;
        if (at.alias) *at.alias = moved;
        applied.insert(er.ray);
    }
    return applied;
}

TEST(CompareTolerances, EveryToleranceHoldsAtHalfAndFailsAtTwice) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const auto clean = perfect_records(f.expected, f.batch);
    ASSERT_EQ(judge(f, clean).failures, 0u);
    const compare::CompareOptions all{.max_mismatching_rays = 100000, .strict = std::nullopt};
    for (const auto& field : toleranced_fields()) {
        const std::string name = std::string(field.stage) + " " + field.field;
        auto within = clean;
        const auto inside = perturb(f, within, field, 0.5);
        EXPECT_GE(inside.size(), 10u) << name;
        const auto v_inside = judge(f, within, all);
        EXPECT_EQ(v_inside.failures, 0u) << name << " at 0.5 T\n" << summary(v_inside);

        auto beyond = clean;
        const auto outside = perturb(f, beyond, field, 2.0);
        EXPECT_GE(outside.size(), 10u) << name;
        std::set<uint32_t> failing;
        for (const auto& m : judge(f, beyond, all).first_mismatches)
            if (m.severity == compare::Severity::failure && m.stage == field.stage && m.field == field.field)
                failing.insert(m.ray);
        EXPECT_EQ(failing, outside) << name << " at 2 T: " << outside.size() << " moved, " << failing.size()
                                    << " failed";
    }
}

// The example: a hit t off by 1e-4 relative fails in every closest-hit field that carries
// one, where T_t is below 1e-4 t. (The fixture's any-hits are all on its spheres, whose T_t exceeds
// 1e-4 t by design; the test above moves those by 2 T_t.)
TEST(CompareTolerances, HitTOffBy1e4RelativeFailsInEveryField) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const auto clean = perfect_records(f.expected, f.batch);
    const compare::CompareOptions all{.max_mismatching_rays = 100000, .strict = std::nullopt};
    for (const auto& field : toleranced_fields()) {
        const std::string fname = field.field;
        if (std::string(field.stage) != "closest_hit" || (fname != "t" && fname != "hit_t")) continue;
        auto rec = clean;
        const auto moved = perturb(f, rec, field, 0, true);
        EXPECT_GE(moved.size(), 10u) << field.stage << " " << fname;
        std::set<uint32_t> failing;
        for (const auto& m : judge(f, rec, all).first_mismatches)
            if (m.severity == compare::Severity::failure && m.field == fname &&
                (m.rule == "R1.2 hit t" || m.rule == "R4 procedural hitT"))
                failing.insert(m.ray);
        EXPECT_EQ(failing, moved) << field.stage << " " << fname;
    }
}

// The barycentric range (u, v >= -T_bary, u + v <= 1 + T_bary) on a hit just outside an edge,
// where the value check alone (|u - u_ref| <= T_bary) would pass.
TEST(CompareTolerances, BarycentricRangeBeyondAnEdge) {
    scene::Scene s = testing::make_scene(
        {{testing::triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2})}}, {testing::instance(0)});
    // Just outside the edge u = 0 (x = -2e-5) and just outside the hypotenuse u + v = 1.
    auto b = testing::batch({testing::ray({-2e-5f, 0.3f, 1}, {0, 0, -1}), testing::ray({0.50001f, 0.5f, 1}, {0, 0, -1})});
    reference::ReferenceScene ref(reference::initial_state(s));
    const auto e = ref.trace(b, {});
    auto rec = perfect_records(e, b, false, false);
    ASSERT_EQ(compare::compare_batch(e, b, rec, {}).failures, 0u);
    for (uint32_t ray = 0; ray < 2; ++ray) ASSERT_TRUE(is_hit(rec.hits[ray])) << "the edge rays hit (MAY)";
    const auto& c0 = e.candidates[reference::acceptable(e, e.rays[0])[0]];
    const auto& c1 = e.candidates[reference::acceptable(e, e.rays[1])[0]];
    ASSERT_LT(c0.attr[0], 0);
    ASSERT_GT(c1.attr[0] + c1.attr[1], 1);
    // u 0.99 T below the reference's (negative) u: within the value tolerance, below -T_bary.
    rec.hits[0].barycentrics[0] = static_cast<float>(c0.attr[0] - 0.99 * c0.attr_tol);
    // u and v each 0.6 T above: within the value tolerance, u + v above 1 + T_bary.
    rec.hits[1].barycentrics[0] = static_cast<float>(c1.attr[0] + 0.6 * c1.attr_tol);
    rec.hits[1].barycentrics[1] = static_cast<float>(c1.attr[1] + 0.6 * c1.attr_tol);
    const auto v = compare::compare_batch(e, b, rec, {});
    ASSERT_EQ(v.failures, 2u) << summary(v);
    ASSERT_EQ(v.failures_by_rule.at("R2.5 barycentrics"), 2u) << summary(v);
    for (const auto& m : v.first_mismatches) EXPECT_EQ(m.expected, "u, v >= -T_bary and u + v <= 1 + T_bary");
}

// Bit-exact fields (R1.4 WorldRayOrigin / WorldRayDirection, R6 RayTmin, the miss RayTmax and the
// hit stages' RayTmax alias of HitT): one ulp off fails, however small the value's magnitude.
TEST(CompareTolerances, BitExactFieldsFailOneUlpOff) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const auto clean = perfect_records(f.expected, f.batch);
    const int chit = static_cast<int>(probes::Stage::closest_hit), miss = static_cast<int>(probes::Stage::miss);
    auto up = [](float& v) { v = std::nextafter(v, std::numeric_limits<float>::infinity()); };
    struct Field {
        const char* rule;
        std::function<bool(probes::BuiltinsRecord&)> apply;
    };
    const std::vector<Field> fields = {
        {"R1.4 WorldRayOrigin", [&](auto& b) { return b.stage[chit].invocations && (up(b.stage[chit].world_origin[0]), true); }},
        {"R1.4 WorldRayDirection", [&](auto& b) { return b.stage[chit].invocations && (up(b.stage[chit].world_direction[2]), true); }},
        {"R6 RayTmin", [&](auto& b) { return b.stage[chit].invocations && (up(b.stage[chit].tmin), true); }},
        {"R6 RayTmax (alias of HitT)", [&](auto& b) { return b.stage[chit].invocations && (up(b.stage[chit].tmax), true); }},
        {"R6 miss RayTmax", [&](auto& b) { return b.stage[miss].invocations && (up(b.stage[miss].tmax), true); }},
    };
    for (const auto& field : fields) {
        auto rec = clean;
        std::set<uint32_t> applied, failing;
        for (uint32_t i = 0; i < rec.builtins.size(); ++i)
            if (field.apply(rec.builtins[i])) applied.insert(i);
        ASSERT_GT(applied.size(), 0u) << field.rule;
        for (const auto& m : judge(f, rec, {.max_mismatching_rays = 100000, .strict = std::nullopt}).first_mismatches)
            if (m.rule == field.rule) failing.insert(m.ray);
        EXPECT_EQ(failing, applied) << field.rule;
    }
}

// Invocation counts at their bounds: one any-hit or intersection fewer than the MUST set, one
// any-hit more than the MAY set where every candidate is listed and none may repeat, an
// intersection shader's RayTmax above the ray's tmax.
TEST(CompareTolerances, InvocationCountsAtTheirBounds) {
    const Fixture f = mutation_fixture(0, 0x0F);
    const auto clean = perfect_records(f.expected, f.batch);
    const compare::CompareOptions all{.max_mismatching_rays = 100000, .strict = std::nullopt};
    auto rays_failing = [&](const probes::BatchRecords& rec, const std::string& rule, const std::string& field) {
        std::set<uint32_t> rays;
        for (const auto& m : judge(f, rec, all).first_mismatches)
            if (m.rule == rule && m.field == field) rays.insert(m.ray);
        return rays;
    };
    auto fewer_any = clean, fewer_isec = clean, more_any = clean, high_tmax = clean;
    std::set<uint32_t> any_applied, isec_applied, high_applied;
    for (const auto& er : f.expected.rays) {
        auto& h = clean.hits[er.ray];
        uint32_t must_any = 0, must_isec = 0;
        const double committed = is_hit(h) ? h.t : std::numeric_limits<double>::infinity();
        for (uint32_t k = 0; k < er.candidate_count; ++k) {
            const auto& c = f.expected.candidates[er.first_candidate + k];
            must_any += reference::any_hit_obligation(er, f.expected, c, committed, false) == reference::Obligation::must;
            must_isec += reference::intersection_required(er, c, committed, false);
        }
        if (must_any > 0 && h.any_hit_invocations == must_any)
            --fewer_any.hits[er.ray].any_hit_invocations, any_applied.insert(er.ray);
        if (must_isec > 0 && h.intersection_invocations == must_isec)
            --fewer_isec.hits[er.ray].intersection_invocations, isec_applied.insert(er.ray);
        auto& is = high_tmax.builtins[er.ray].stage[static_cast<int>(probes::Stage::intersection)];
        if (is.invocations > 0)
            is.tmax = std::nextafter(f.batch.rays[er.ray].tmax, std::numeric_limits<float>::infinity()),
            high_applied.insert(er.ray);
    }
    ASSERT_GT(any_applied.size(), 10u);
    ASSERT_GT(isec_applied.size(), 10u);
    ASSERT_GT(high_applied.size(), 10u);
    EXPECT_EQ(rays_failing(fewer_any, "R5.4 any-hit MUST", "any_hit_invocations"), any_applied);
    EXPECT_EQ(rays_failing(fewer_isec, "R4 intersection MUST", "intersection_invocations"), isec_applied);
    EXPECT_EQ(rays_failing(high_tmax, "R6 RayTmax (intersection)", "tmax"), high_applied);
    // One any-hit more than may run, on a quad whose primitives may not repeat (NO_DUPLICATE).
    auto quad = testing::triangles({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3},
                                   model::geometry_flag::no_duplicate_any_hit);
    scene::Scene s = testing::make_scene({{quad}}, {testing::instance(0)});
    s.sbt.hit_groups = {model::HitGroup{true, true, model::AnyHitAction::accept, false}};
    // tmax just past the hit: every candidate is listed (candidates_complete_to >= tmax).
    auto b = testing::batch({testing::ray({0.25f, 0.75f, 1}, {0, 0, -1}, 0.0f, 1.001f)});
    reference::ReferenceScene ref(reference::initial_state(s));
    const auto e = ref.trace(b, {});
    auto rec = perfect_records(e, b, false, false);
    ASSERT_EQ(compare::compare_batch(e, b, rec, {}).failures, 0u);
    ASSERT_EQ(rec.hits[0].any_hit_invocations, 1u);
    rec.hits[0].any_hit_invocations = 2;
    const auto v = compare::compare_batch(e, b, rec, {});
    EXPECT_EQ(v.failures_by_rule.count("R5.3 NO_DUPLICATE_ANY_HIT"), 1u) << summary(v);
}

}  // namespace
}  // namespace asb
