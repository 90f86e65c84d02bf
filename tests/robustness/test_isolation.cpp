// Unit tests of the isolation helpers that need no device: the per-case timeout, the size of a
// case's work, signal names and the test hooks; and the keys pipelines are shared between cases
// by. The worker processes themselves are exercised by robustness.sh through the asbench binary.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <functional>
#include <set>

#include "model/case_loader.hpp"
#include "isolation/case_budget.hpp"
#include "isolation/case_worker.hpp"
#include "isolation/test_hooks.hpp"
#include "runner/device_pool.hpp"
#include "scene/scene.hpp"

namespace {

using asb::isolation::CaseSize;
using asb::isolation::TimeoutPolicy;

// One triangle in a BLAS with one update step, three instances, one TLAS frame, two batches of
// 8 and 3 rays, trace timed: 3 scene states (initial, after the update, after the frame).
constexpr const char* sized_case = R"({
  "name": "sized",
  "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
  "blases": [{"name": "b", "geometries": ["tri"], "build_flags": ["allow_update"],
              "updates": [{"geometries": [{"geometry": "tri", "positions": [[0, 0, 1], [1, 0, 1], [0, 1, 1]]}]}]}],
  "tlas": {"instances": [{"blas": "b"}, {"blas": "b", "transform": {"translate": [2, 0, 0]}},
                         {"blas": "b", "transform": {"translate": [4, 0, 0]}}],
           "frames": [{"motion": {"kind": "orbit", "degrees": 10}}]},
  "ray_batches": [{"name": "a", "generator": {"kind": "ortho_grid", "width": 4, "height": 2, "size": 7, "z": 5}},
                  {"name": "b", "generator": {"kind": "ortho_grid", "width": 3, "height": 1, "size": 7, "z": 5}}],
  "check": {"timed": ["trace"]}
})";

TEST(CaseSize, CountsEveryBuildAndEveryTracedState) {
    auto loaded = asb::model::load_case_text(sized_case, "sized.json", ".");
    ASSERT_TRUE(loaded.value) << (loaded.errors.empty() ? ""
                                                        : asb::model::format_diagnostic(loaded.errors[0]));
    auto scene = asb::scene::build_scene(*loaded.value, ".");
    CaseSize size = asb::isolation::case_size(*loaded.value, scene);
    const uint64_t states = 3;
    // BLAS: the build, then the update and its comparison rebuild; TLAS: built once per state.
    EXPECT_EQ(size.primitive_builds, 1u * (1 + 2) + 3u * states);
    EXPECT_EQ(size.ray_traces, (8u + 3u) * states);
    // Each batch's trace is timed in each traced state (the degradation after updates).
    EXPECT_EQ(size.timed_metrics, 2u * states);
    EXPECT_EQ(size.pipelines, 1u);
}

TEST(CaseTimeout, FixedOverrideWinsWhateverTheSize) {
    TimeoutPolicy p;
    p.fixed_seconds = 3;
    CaseSize huge{1u << 30, 1u << 30, 50, 4};
    EXPECT_EQ(asb::isolation::case_timeout_seconds(p, std::nullopt), 3);
    EXPECT_EQ(asb::isolation::case_timeout_seconds(p, huge), 3);
}

TEST(CaseTimeout, GrowsWithEveryTermOfTheSize) {
    TimeoutPolicy p;
    const double base = asb::isolation::case_timeout_seconds(p, std::nullopt);
    EXPECT_GE(base, p.base_seconds);
    EXPECT_EQ(asb::isolation::case_timeout_seconds(p, CaseSize{}), base);
    CaseSize s{1000, 1000, 1, 1};
    const double t = asb::isolation::case_timeout_seconds(p, s);
    EXPECT_GT(t, base);
    for (int term = 0; term < 4; ++term) {
        CaseSize bigger = s;
        if (term == 0) bigger.primitive_builds *= 10;
        if (term == 1) bigger.ray_traces *= 10;
        if (term == 2) bigger.timed_metrics *= 10;
        if (term == 3) bigger.pipelines *= 10;
        EXPECT_GT(asb::isolation::case_timeout_seconds(p, bigger), t) << "term " << term;
    }
    // A timed metric costs at least its time budget.
    CaseSize one_more = s;
    one_more.timed_metrics += 1;
    EXPECT_GE(asb::isolation::case_timeout_seconds(p, one_more) - t, p.time_budget_seconds * p.slowdown);
}

TEST(CaseTimeout, SlowdownScalesTheWholeLimit) {
    TimeoutPolicy p;
    CaseSize s{1000, 1000, 2, 1};
    const double plain = asb::isolation::case_timeout_seconds(p, s);
    p.slowdown = 3;
    EXPECT_DOUBLE_EQ(asb::isolation::case_timeout_seconds(p, s), 3 * plain);
}

TEST(Signals, AreNamedWithTheirDescription) {
    EXPECT_EQ(asb::isolation::describe_signal(SIGSEGV).rfind("SIGSEGV (", 0), 0u);
    EXPECT_NE(asb::isolation::describe_signal(SIGKILL).find("SIGKILL"), std::string::npos);
    EXPECT_NE(asb::isolation::describe_signal(SIGINT).find("SIGINT"), std::string::npos);
}

TEST(TestHooks, AreReadFromTheEnvironmentByTheTestBinaryOnly) {
    // This test links the environment hooks, as asbench_testing does (the shipped asbench links
    // test_hooks_none.cpp, which returns none).
    ::unsetenv("ASBENCH_TEST_CRASH_CASE");
    ::unsetenv("ASBENCH_TEST_HANG_CASE");
    ::unsetenv("ASBENCH_TEST_OOM_CASE");
    ::unsetenv("ASBENCH_TEST_CORRUPT_INSTANCE");
    auto none = asb::isolation::test_hooks();
    EXPECT_FALSE(none.before_case);
    EXPECT_FALSE(none.tamper_device_instances);
    ::setenv("ASBENCH_TEST_CORRUPT_INSTANCE", "1", 1);
    auto hooks = asb::isolation::test_hooks();
    ASSERT_TRUE(hooks.tamper_device_instances);
    std::vector<asb::scene::Instance> instances(2);
    instances[0].transform = {1, 0, 0, 5, 0, 1, 0, 0, 0, 0, 1, 0};
    hooks.tamper_device_instances(instances);
    EXPECT_EQ(instances[0].transform[3], 6.0f);
    EXPECT_EQ(instances[1].transform[3], 0.0f);
    ::unsetenv("ASBENCH_TEST_CORRUPT_INSTANCE");
    ::setenv("ASBENCH_TEST_CRASH_CASE", "crasher", 1);
    EXPECT_TRUE(asb::isolation::test_hooks().before_case);
    ::unsetenv("ASBENCH_TEST_CRASH_CASE");
}

TEST(PipelineKeys, EveryFieldOfARayTracingPipelineChangesItsKey) {
    using asb::probes::ShaderSet;
    using asb::vk::PipelineDescription;
    const ShaderSet shaders{"probe.rgen", "probe.rmiss", "probe.rchit", std::nullopt, std::nullopt};
    PipelineDescription description;
    description.hit_groups = {asb::vk::HitGroupShaders{}};
    const std::vector<std::function<void(ShaderSet&, PipelineDescription&)>> edits = {
        [](ShaderSet& s, PipelineDescription&) { s.raygen = "probe.rgen.builtins"; },
        [](ShaderSet& s, PipelineDescription&) { s.miss = "probe.rmiss.builtins"; },
        [](ShaderSet& s, PipelineDescription&) { s.closest_hit = "probe.rchit.builtins"; },
        [](ShaderSet& s, PipelineDescription&) { s.any_hit = "probe.rahit"; },
        [](ShaderSet& s, PipelineDescription&) { s.intersection = "probe.rint"; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups[0].procedural = true; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups[0].closest_hit = false; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups[0].any_hit = true; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups[0].intersection = true; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups[0].any_hit_action = 2; },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups.push_back(d.hit_groups[0]); },
        [](ShaderSet&, PipelineDescription& d) { d.hit_groups.clear(); },
        [](ShaderSet&, PipelineDescription& d) { d.miss_shaders = 2; },
        [](ShaderSet&, PipelineDescription& d) {
            d.flags = VK_PIPELINE_CREATE_RAY_TRACING_SKIP_AABBS_BIT_KHR;
        },
        [](ShaderSet&, PipelineDescription& d) { d.bindings.builtins = true; },
        [](ShaderSet&, PipelineDescription& d) { d.bindings.log = true; },
        [](ShaderSet&, PipelineDescription& d) { d.bindings.aabb_table = true; },
        [](ShaderSet&, PipelineDescription& d) { d.push_constant_bytes = 28; },
    };
    std::set<std::string> keys{asb::runner::ray_tracing_pipeline_key(shaders, description)};
    EXPECT_EQ(asb::runner::ray_tracing_pipeline_key(shaders, description), *keys.begin());
    for (const auto& edit : edits) {
        ShaderSet s = shaders;
        PipelineDescription d = description;
        edit(s, d);
        keys.insert(asb::runner::ray_tracing_pipeline_key(s, d));
    }
    EXPECT_EQ(keys.size(), edits.size() + 1);
}

TEST(PipelineKeys, ComputeKeysDifferInModuleBindingsAndPushConstants) {
    const std::vector<VkDescriptorSetLayoutBinding> bindings = {
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
    auto more = bindings;
    more.push_back({4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
    auto other_type = bindings;
    other_type[1].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    const std::set<std::string> keys = {asb::runner::compute_pipeline_key("probe.comp", bindings, 28),
                                        asb::runner::compute_pipeline_key("probe.comp.log", bindings, 28),
                                        asb::runner::compute_pipeline_key("probe.comp", more, 28),
                                        asb::runner::compute_pipeline_key("probe.comp", other_type, 28),
                                        asb::runner::compute_pipeline_key("probe.comp", bindings, 24)};
    EXPECT_EQ(keys.size(), 5u);
    EXPECT_EQ(asb::runner::compute_pipeline_key("probe.comp", bindings, 28),
              asb::runner::compute_pipeline_key("probe.comp", bindings, 28));
}

// Each enabled feature set is its own VkDevice and VkPipelineCache, so each has its own file:
// one shared file kept only the pipelines of the session destroyed last.
TEST(PipelineKeys, EachFeatureSetHasItsOwnPipelineCacheFile) {
    asb::vk::Capabilities caps;
    caps.driver_name = "llvmpipe";
    caps.driver_version = "25.0.7";
    std::set<std::string> names;
    for (int bits = 0; bits < 16; ++bits) {
        asb::vk::DeviceFeatures f;
        f.ray_query = bits & 1;
        f.maintenance1 = bits & 2;
        f.primitive_culling = bits & 4;
        f.position_fetch = bits & 8;
        const std::string name = asb::runner::pipeline_cache_file_name(caps, f);
        EXPECT_EQ(name.rfind("pipelines-lavapipe-25.0.7-", 0), 0u) << name;
        names.insert(name);
    }
    EXPECT_EQ(names.size(), 16u);
}

}  // namespace
