// The ray-query probe in each stage: what each stage needs of the device, its modules (all built),
// its bindings, and the fragment stage's pixel grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "probes/query_stages.hpp"

namespace asb::probes {
namespace {

constexpr model::Api query_apis[] = {model::Api::ray_query, model::Api::ray_query_fragment,
                                     model::Api::ray_query_vertex, model::Api::ray_query_raygen,
                                     model::Api::ray_query_closest_hit};

vk::Capabilities lavapipe_like() {
    vk::Capabilities c;
    c.ray_query = c.fragment_stores = c.vertex_stores = true;
    return c;
}

TEST(QueryStages, EveryStageRunsWhereTheDeviceHasRayQueryAndStores) {
    for (auto api : query_apis) EXPECT_EQ(query_stage_lacks(api, lavapipe_like()), "") << model::to_string(api);
    EXPECT_EQ(query_stage_lacks(model::Api::pipeline, vk::Capabilities{}), "");
}

TEST(QueryStages, NoRayQueryLacksEveryStage) {
    auto caps = lavapipe_like();
    caps.ray_query = false;
    for (auto api : query_apis) EXPECT_EQ(query_stage_lacks(api, caps), "ray query") << model::to_string(api);
}

TEST(QueryStages, VertexAndFragmentNeedTheirStoreFeatures) {
    auto caps = lavapipe_like();
    caps.fragment_stores = false;
    EXPECT_NE(query_stage_lacks(model::Api::ray_query_fragment, caps).find("fragmentStoresAndAtomics"),
              std::string::npos);
    EXPECT_EQ(query_stage_lacks(model::Api::ray_query_vertex, caps), "");
    caps = lavapipe_like();
    caps.vertex_stores = false;
    EXPECT_NE(query_stage_lacks(model::Api::ray_query_vertex, caps).find("vertexPipelineStoresAndAtomics"),
              std::string::npos);
    EXPECT_EQ(query_stage_lacks(model::Api::ray_query_fragment, caps), "");
}

TEST(QueryStages, EnablingAStageAsksForExactlyItsFeatures) {
    vk::DeviceFeatures f;
    enable_query_stage(model::Api::pipeline, f);
    EXPECT_EQ(f, vk::DeviceFeatures{});
    enable_query_stage(model::Api::ray_query_raygen, f);
    EXPECT_TRUE(f.ray_query);
    EXPECT_FALSE(f.fragment_stores || f.vertex_stores);
    enable_query_stage(model::Api::ray_query_fragment, f);
    EXPECT_TRUE(f.fragment_stores);
    EXPECT_FALSE(f.vertex_stores);
}

TEST(QueryStages, EveryModuleWasBuiltAndStagesDiffer) {
    std::vector<std::string> names;
    for (auto api : query_apis)
        for (int variant = 0; variant < 4; ++variant) {
            names.push_back(query_module(api, variant & 1, variant & 2));
            EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(ASBENCH_SPIRV_DIR) / (names.back() + ".spv")))
                << names.back();
        }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
    for (const char* helper : {"query_fullscreen.vert", "query_trigger.rgen", "query_trigger.rmiss"})
        EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(ASBENCH_SPIRV_DIR) / (std::string(helper) + ".spv")))
            << helper;
    EXPECT_THROW(query_module(model::Api::pipeline, false), std::logic_error);
}

TEST(QueryStages, BindingsAreSeenByTheStageAndTheTriggerOnlyInClosestHit) {
    ProbeNeeds needs;
    for (auto api : query_apis) {
        const auto b = query_bindings(api, needs);
        const bool has_trigger = std::any_of(b.begin(), b.end(), [](const auto& x) { return x.binding == 7; });
        EXPECT_EQ(has_trigger, api == model::Api::ray_query_closest_hit) << model::to_string(api);
        EXPECT_FALSE(std::any_of(b.begin(), b.end(), [](const auto& x) { return x.binding == 4; }));
        EXPECT_NE(b.front().stageFlags & query_shader_stages(api), 0u);
    }
    needs.log = true;
    const auto b = query_bindings(model::Api::ray_query_fragment, needs);
    EXPECT_TRUE(std::any_of(b.begin(), b.end(), [](const auto& x) { return x.binding == 4; }));
    EXPECT_EQ(b.front().stageFlags, VK_SHADER_STAGE_FRAGMENT_BIT);
}

TEST(QueryStages, FragmentGridKeepsA2DLaunchAndFolds1DBatchesIntoRows) {
    auto g = fragment_grid(64 * 48, 64, 48);
    EXPECT_EQ(g.width, 64u);
    EXPECT_EQ(g.height, 48u);
    g = fragment_grid(10000, 10000, 1);
    EXPECT_EQ(g.width, fragment_grid_max);
    EXPECT_EQ(g.height, 3u);  // 4096 * 3 >= 10000 pixels, the rest unused
    g = fragment_grid(5, 5, 1);
    EXPECT_EQ(g.width, 5u);
    EXPECT_EQ(g.height, 1u);
    g = fragment_grid(0, 0, 0);
    EXPECT_EQ(g.width, 1u);
    EXPECT_THROW(fragment_grid(fragment_grid_max * fragment_grid_max + 1, 1, 1), std::runtime_error);
    g = fragment_grid(8192 * 2, 8192, 2);  // too wide for a 2D grid: folded into rows
    EXPECT_EQ(g.width, fragment_grid_max);
    EXPECT_EQ(g.height, 4u);
}

}  // namespace
}  // namespace asb::probes
