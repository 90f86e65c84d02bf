// The runner's host-side helpers, without a device: the features a case needs from a device,
// the names of the metrics it times, the stress metrics, the reference cache (its disk entries
// and its rebuild of the reference scene when the traced state changes) and the coverage items.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "model/case_loader.hpp"
#include "runner/case_runner.hpp"
#include "runner/case_steps.hpp"
#include "runner/coverage.hpp"
#include "runner/reference_cache.hpp"
#include "scene_builders.hpp"

namespace asb::runner {
namespace {

namespace fs = std::filesystem;

// A case from JSON text around a 4x4 grid; `extra` adds top-level keys (",\"check\": ...").
model::Case case_of(const std::string& extra, const std::string& blas_extra = "",
                    const std::string& batch_extra = "") {
    const std::string text = R"({"name": "c", "geometries": [{"name": "g", "generator": {"kind": "grid", "nx": 4, "ny": 4}}],
      "blases": [{"name": "b", "geometries": ["g"])" + blas_extra + R"(}],
      "ray_batches": [{"name": "rays", "generator": {"kind": "ortho_grid", "width": 4, "height": 4})" +
                             batch_extra + "}]" + extra + "}";
    const model::LoadResult loaded = model::load_case_text(text, "c.json", ".");
    if (!loaded.value) {
        std::string all;
        for (const auto& d : loaded.errors) all += d.message + "\n";
        ADD_FAILURE() << all << text;
        return {};
    }
    return *loaded.value;
}

vk::Capabilities everything() {
    vk::Capabilities caps;
    caps.acceleration_structure = caps.ray_tracing_pipeline = caps.ray_query = caps.position_fetch = true;
    caps.maintenance1 = caps.primitive_culling = caps.host_commands = true;
    return caps;
}

TEST(NeededFeatures, NothingBeyondTheBaseForAPlainCase) {
    std::string missing = "stale";
    const vk::DeviceFeatures f = needed_features(case_of(""), vk::Capabilities{}, missing);
    EXPECT_EQ(f, vk::DeviceFeatures{});
    EXPECT_EQ(missing, "");
}

TEST(NeededFeatures, RequiredFeaturesAreEnabledOrNamedAsMissing) {
    const auto c = case_of(R"(, "requires": ["ray_query", "ray_tracing_maintenance1", "primitive_culling"])");
    std::string missing;
    const vk::DeviceFeatures on = needed_features(c, everything(), missing);
    EXPECT_TRUE(on.ray_query);
    EXPECT_TRUE(on.maintenance1);
    EXPECT_TRUE(on.primitive_culling);
    EXPECT_EQ(missing, "");
    vk::Capabilities none;
    needed_features(c, none, missing);
    EXPECT_EQ(missing, "device lacks ray query, VK_KHR_ray_tracing_maintenance1, rayTraversalPrimitiveCulling");
    // host_commands is checked, not enabled (no DeviceFeatures field); lavapipe lacks it.
    needed_features(case_of(R"(, "requires": ["host_commands"])"), none, missing);
    EXPECT_EQ(missing, "device lacks accelerationStructureHostCommands");
    // Position fetch: enabled where the device has it (the probe is patched at the SPIR-V level).
    EXPECT_TRUE(needed_features(case_of(R"(, "requires": ["position_fetch"])"), everything(), missing).position_fetch);
    EXPECT_EQ(missing, "");
    needed_features(case_of(R"(, "requires": ["position_fetch"])"), none, missing);
    EXPECT_EQ(missing, "device lacks VK_KHR_ray_tracing_position_fetch");
}

TEST(NeededFeatures, ThePositionsProbeNeedsPositionFetchAndSkipsWithoutIt) {
    std::string missing;
    const auto c = case_of(R"(, "check": {"apis": ["pipeline", "ray_query"], "probes": ["hit", "positions"]})",
                           R"(, "build_flags": ["allow_data_access"])");
    EXPECT_TRUE(needed_features(c, everything(), missing).position_fetch);
    EXPECT_EQ(missing, "");
    // The NVIDIA GPU here: ray tracing pipeline, no ray query, no position fetch.
    vk::Capabilities nvidia = everything();
    nvidia.ray_query = nvidia.position_fetch = false;
    needed_features(c, nvidia, missing);
    EXPECT_EQ(missing, "device lacks VK_KHR_ray_tracing_position_fetch (check.probes \"positions\")");
}

TEST(NeededFeatures, SkipFlagsNeedPrimitiveCulling) {
    std::string missing;
    const auto ray_flags = case_of("", "", R"(, "flags": ["skip_aabbs"])");
    EXPECT_TRUE(needed_features(ray_flags, everything(), missing).primitive_culling);
    needed_features(ray_flags, vk::Capabilities{}, missing);
    EXPECT_EQ(missing, "device lacks rayTraversalPrimitiveCulling (Skip* ray flags)");
    const auto pipeline_flags = case_of("", "", R"(, "pipeline_flags": ["skip_triangles"])");
    needed_features(pipeline_flags, vk::Capabilities{}, missing);
    EXPECT_EQ(missing, "device lacks rayTraversalPrimitiveCulling (pipeline skip flags)");
}

TEST(NeededFeatures, RayQueryAloneSkipsWithBothItIsOptional) {
    std::string missing;
    const auto alone = case_of(R"(, "check": {"apis": ["ray_query"]})");
    needed_features(alone, vk::Capabilities{}, missing);
    EXPECT_EQ(missing, "device lacks ray_query: ray query");  // each API that cannot run, named
    const auto both = case_of(R"(, "check": {"apis": ["pipeline", "ray_query"]})");
    EXPECT_FALSE(needed_features(both, vk::Capabilities{}, missing).ray_query);
    EXPECT_EQ(missing, "");
    EXPECT_TRUE(needed_features(both, everything(), missing).ray_query);
    // Built-in probes read gl_CullMaskEXT where the device has maintenance1, never require it.
    const auto builtins = case_of(R"(, "check": {"probes": ["hit", "builtins"]})");
    EXPECT_TRUE(needed_features(builtins, everything(), missing).maintenance1);
    EXPECT_FALSE(needed_features(builtins, vk::Capabilities{}, missing).maintenance1);
    EXPECT_EQ(missing, "");
}

TEST(TimedMetricNames, OnePerTimedOperationInOrder) {
    EXPECT_TRUE(timed_metric_names(case_of("")).empty());
    const auto c = case_of(R"(, "check": {"timed": ["blas_build", "tlas_build", "trace", "reference", "compaction", "serialization"],
                                           "apis": ["pipeline", "ray_query"]})",
                           R"(, "build_flags": ["allow_compaction"], "compact": true, "serialize": true)");
    EXPECT_EQ(timed_metric_names(c),
              (std::vector<std::string>{"blas_build:b", "compact:b", "serialize:b", "deserialize:b", "tlas_build",
                                        "trace:rays", "trace:rays [ray_query]", "reference:rays"}));
    // Pipeline skip flags: that batch is traced through the pipeline only.
    const auto skip = case_of(R"(, "check": {"timed": ["trace"], "apis": ["pipeline", "ray_query"]})", "",
                              R"(, "pipeline_flags": ["skip_aabbs"])");
    EXPECT_EQ(timed_metric_names(skip), (std::vector<std::string>{"trace:rays"}));
}

TEST(TimedMetricNames, UpdatesAndSeveralBlases) {
    const std::string text = R"({"name": "u", "geometries": [{"name": "g", "generator": {"kind": "grid", "nx": 2, "ny": 2}},
        {"name": "h", "generator": {"kind": "grid", "nx": 2, "ny": 2}}],
      "blases": [{"name": "one", "geometries": ["g"], "build_flags": ["allow_update"],
                  "updates": [{"geometries": [{"geometry": "g", "deform": {"kind": "wave", "amplitude": 0.1}}]},
                              {"geometries": [{"geometry": "g", "deform": {"kind": "wave", "amplitude": 0.2}}]}]},
                 {"name": "two", "geometries": ["h"]}],
      "ray_batches": [{"name": "r", "generator": {"kind": "ortho_grid", "width": 2, "height": 2}}],
      "check": {"timed": ["blas_build", "update"]}})";
    const auto loaded = model::load_case_text(text, "u.json", ".");
    ASSERT_TRUE(loaded.value) << (loaded.errors.empty() ? "" : loaded.errors[0].message);
    EXPECT_EQ(timed_metric_names(*loaded.value),
              (std::vector<std::string>{"blas_build:one", "blas_build:two", "blas_build_batched",
                                        "blas_build_one_call_each", "update:one#1", "rebuild:one#1", "update:one#2",
                                        "rebuild:one#2"}));
}

TEST(StressMetrics, WorstOverBatchesAndTheMissRate) {
    result::CaseResult r;
    r.batches.resize(2);
    r.batches[0].failures = 2, r.batches[1].failures = 3;
    r.batches[0].watertight_violations = 1;
    r.batches[0].errors["t"].max_ulps = 4, r.batches[0].errors["t"].p99_ulps = 2;
    r.batches[1].errors["t"].max_ulps = 7, r.batches[1].errors["t"].p99_ulps = 1;
    r.batches[1].errors["barycentrics"].max_abs = 1e-4;
    emit_stress_metrics({"offset_baked", 1e5}, {.rays_with_candidates = 200, .missed = 3}, r);
    const std::string p = "stress:offset_baked/";
    EXPECT_EQ(r.metrics.at(p + "t_error_max_ulps:100000"), 7);
    EXPECT_EQ(r.metrics.at(p + "t_error_p99_ulps:100000"), 2);
    EXPECT_EQ(r.metrics.at(p + "barycentric_error_max:100000"), 1e-4);
    EXPECT_EQ(r.metrics.at(p + "failures:100000"), 5);
    EXPECT_EQ(r.metrics.at(p + "watertight_violations:100000"), 1);
    EXPECT_EQ(r.metrics.at(p + "miss_rate:100000"), 0.015);
    EXPECT_EQ(r.metrics.size(), 6u);
    // No ray with a candidate: no miss rate (0 / 0 is not a rate).
    result::CaseResult none;
    emit_stress_metrics({"s", 0.5}, {}, none);
    EXPECT_EQ(none.metrics.count("stress:s/miss_rate:0.5"), 0u);
    EXPECT_EQ(none.metrics.at("stress:s/failures:0.5"), 0);
}

TEST(StressMetrics, PerApiBesideThePipelinesFigures) {
    result::CaseResult r;
    r.batches.resize(3);
    r.batches[0].batch = "edge";
    r.batches[0].failures = 1;
    r.batches[1].batch = "edge [ray_query]";
    r.batches[1].failures = 4;
    r.batches[1].errors["t"].max_ulps = 9;
    r.batches[2].batch = "edge [ray_query@fragment]@frame1";
    r.batches[2].watertight_violations = 2;
    emit_stress_metrics({"grazing", 2}, {}, r);
    const std::string p = "stress:grazing/";
    // The unsuffixed figures are the pipeline's alone.
    EXPECT_EQ(r.metrics.at(p + "failures:2"), 1);
    EXPECT_EQ(r.metrics.at(p + "t_error_max_ulps:2"), 0);
    EXPECT_EQ(r.metrics.at(p + "failures@pipeline:2"), 1);
    EXPECT_EQ(r.metrics.at(p + "failures@ray_query:2"), 4);
    EXPECT_EQ(r.metrics.at(p + "t_error_max_ulps@ray_query:2"), 9);
    EXPECT_EQ(r.metrics.at(p + "watertight_violations@ray_query@fragment:2"), 2);
    EXPECT_EQ(r.metrics.at(p + "failures@ray_query@fragment:2"), 0);
    // A case traced through ray query alone: the unsuffixed figures are its, no per-API copies.
    result::CaseResult query_only;
    query_only.batches.resize(1);
    query_only.batches[0].batch = "edge [ray_query]";
    query_only.batches[0].failures = 3;
    emit_stress_metrics({"grazing", 2}, {}, query_only);
    EXPECT_EQ(query_only.metrics.at(p + "failures:2"), 3);
    EXPECT_EQ(query_only.metrics.count(p + "failures@ray_query:2"), 0u);
}

// ---- the reference cache ----

scene::Scene two_levels(float z) {
    return testing::make_scene({{testing::grid(2, 2, 2.0f, z)}}, {testing::instance(0)});
}

TEST(ReferenceCache, ComputesOnceThenReadsTheDiskEntry) {
    const fs::path dir = fs::path(::testing::TempDir()) / ("asbench-reference-cache-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const scene::Scene s = two_levels(0);
    const auto batch = testing::batch({testing::ray({0.5f, 0.5f, 3}, {0, 0, -1})});
    result::WorkLedger ledger;
    ReferenceCache cache(dir, ledger);
    const auto first = cache.get(reference::initial_state(s), batch, {});
    EXPECT_EQ(ledger.reference_computed, 1u);
    EXPECT_EQ(ledger.reference_cache_hits, 0u);
    ASSERT_TRUE(fs::is_directory(dir)) << "an entry is written";
    // Another cache (a later run) finds it on disk: the same bytes, nothing computed.
    result::WorkLedger later;
    ReferenceCache again(dir, later);
    const auto second = again.get(reference::initial_state(s), batch, {});
    EXPECT_EQ(later.reference_computed, 0u);
    EXPECT_EQ(later.reference_cache_hits, 1u);
    EXPECT_EQ(reference::to_bytes(second), reference::to_bytes(first));
    EXPECT_TRUE(later.cache_problems.empty());
    // A different batch is a different entry.
    const auto other = again.get(reference::initial_state(s), testing::batch({testing::ray({1.5f, 0.5f, 3}, {0, 0, -1})}), {});
    EXPECT_EQ(later.reference_computed, 1u);
    fs::remove_all(dir);
}

TEST(ReferenceCache, WithoutAFolderEveryTraceIsComputed) {
    const scene::Scene s = two_levels(0);
    const auto batch = testing::batch({testing::ray({0.5f, 0.5f, 3}, {0, 0, -1})});
    result::WorkLedger ledger;
    ReferenceCache cache({}, ledger);
    cache.get(reference::initial_state(s), batch, {});
    cache.get(reference::initial_state(s), batch, {});
    EXPECT_EQ(ledger.reference_computed, 2u);
    EXPECT_EQ(ledger.reference_cache_hits, 0u);
    EXPECT_GE(cache.last_compute_seconds(), 0.0);
}

double only_t(const reference::ExpectedBatch& e) {
    EXPECT_EQ(e.rays.size(), 1u);
    const auto acceptable = reference::acceptable(e, e.rays.at(0));
    EXPECT_EQ(acceptable.size(), 1u);
    return acceptable.empty() ? -1 : e.candidates[acceptable[0]].t;
}

// The reference scene is rebuilt when the traced state is another one (a BLAS update gives each
// BLAS a new state, a TLAS frame new instances), and kept for the same state: a stale BVH would
// give the old t.
TEST(ReferenceCache, RebuildsTheSceneWhenTheTracedStateChanges) {
    scene::Scene s = two_levels(0);
    const auto batch = testing::batch({testing::ray({0.3f, 0.6f, 3}, {0, 0, -1})});
    result::WorkLedger ledger;
    ReferenceCache cache({}, ledger);
    const reference::SceneState first = reference::initial_state(s);
    EXPECT_NEAR(only_t(cache.get(first, batch, {})), 3.0, 1e-9);
    // An update step: the same BLAS, new positions (z = 1), in a state of its own.
    const scene::Scene lifted = two_levels(1);
    reference::SceneState updated = first;
    updated.blas_states = {&lifted.blases[0].built};
    EXPECT_NEAR(only_t(cache.get(updated, batch, {})), 2.0, 1e-9);
    EXPECT_NEAR(only_t(cache.get(first, batch, {})), 3.0, 1e-9);
    // A TLAS frame: instances moved down by 1.
    std::vector<scene::Instance> frame = s.tlas.instances;
    frame[0].transform[11] = -1;
    reference::SceneState framed = first;
    framed.instances = &frame;
    EXPECT_NEAR(only_t(cache.get(framed, batch, {})), 4.0, 1e-9);
    EXPECT_EQ(ledger.reference_computed, 4u);
}

// ---- coverage items ----

TEST(Coverage, ItemsOfAPlainCase) {
    const auto c = case_of("");
    const auto items = coverage_items(c, probes::probe_needs(c, false, false), false);
    const std::set<std::string> got(items.begin(), items.end());
    EXPECT_EQ(got.size(), items.size()) << "each item once";
    EXPECT_TRUE(std::is_sorted(items.begin(), items.end()));
    for (const char* want : {"api:pipeline", "vertex_format:r32g32b32_sfloat", "index_type:uint32"})
        EXPECT_TRUE(got.count(want)) << want;
    EXPECT_FALSE(got.count("api:compaction"));
    EXPECT_EQ(std::count_if(items.begin(), items.end(), [](const std::string& i) { return i.rfind("builtin:", 0) == 0; }),
              0);
}

TEST(Coverage, BuiltinsPerStageFlagsControlsAndApis) {
    const auto c = case_of(R"(, "check": {"probes": ["hit", "builtins"], "apis": ["pipeline", "ray_query"]},
        "sbt": {"hit_groups": [{"any_hit": true, "any_hit_action": "ignore"}], "miss_shaders": 2})",
                           R"(, "build_flags": ["allow_compaction", "prefer_fast_trace"], "compact": true)",
                           R"(, "flags": ["cull_back_facing_triangles", "terminate_on_first_hit"], "cull_mask": 15, "miss_index": 1)");
    const auto needs = probes::probe_needs(c, false, true);
    const auto items = coverage_items(c, needs, false);
    const std::set<std::string> got(items.begin(), items.end());
    for (const char* want :
         {"builtin:gl_LaunchIDEXT@raygen", "builtin:gl_HitTEXT@closest_hit", "builtin:gl_HitTEXT@any_hit",
          "builtin:gl_RayTmaxEXT@miss", "builtin:gl_CullMaskEXT@any_hit", "ray_flag:cull_back_facing_triangles",
          "ray_flag:terminate_on_first_hit", "control:cull_mask", "control:miss_index", "any_hit:ignoreIntersectionEXT",
          "api:ray_query", "api:pipeline", "api:compaction", "build_flag:allow_compaction",
          "build_flag:prefer_fast_trace"})
        EXPECT_TRUE(got.count(want)) << want;
    // No raygen gl_CullMaskEXT (the ray has none there), no hit built-ins in raygen or miss.
    EXPECT_FALSE(got.count("builtin:gl_CullMaskEXT@raygen"));
    EXPECT_FALSE(got.count("builtin:gl_HitTEXT@miss"));
    EXPECT_FALSE(got.count("builtin:gl_HitTEXT@intersection"));
    EXPECT_FALSE(got.count("control:sbt_record_offset"));
    // Without maintenance1, no gl_CullMaskEXT at all.
    const auto without = coverage_items(c, probes::probe_needs(c, false, false), false);
    EXPECT_EQ(std::count_if(without.begin(), without.end(),
                            [](const std::string& i) { return i.find("gl_CullMaskEXT") != std::string::npos; }),
              0);
}

TEST(Coverage, AabbShapesOnlyWhereTheSceneReachesThem) {
    const std::string text = R"({"name": "a", "geometries": [{"name": "boxes", "type": "aabbs", "boxes": [[0, 0, 0, 1, 1, 1]], "shape": "sphere"}],
      "ray_batches": [{"generator": {"kind": "ortho_grid", "width": 2, "height": 2}}], "sbt": {"hit_groups": [{"intersection": true}]}})";
    const auto loaded = model::load_case_text(text, "a.json", ".");
    ASSERT_TRUE(loaded.value);
    const auto& c = *loaded.value;
    const auto reached = coverage_items(c, probes::probe_needs(c, true, false), true);
    EXPECT_TRUE(std::count(reached.begin(), reached.end(), "aabb_shape:sphere"));
    EXPECT_TRUE(std::count(reached.begin(), reached.end(), "procedural:reportIntersectionEXT"));
    const auto unreached = coverage_items(c, probes::probe_needs(c, false, false), false);
    EXPECT_FALSE(std::count(unreached.begin(), unreached.end(), "aabb_shape:sphere"));
}

}  // namespace
}  // namespace asb::runner
