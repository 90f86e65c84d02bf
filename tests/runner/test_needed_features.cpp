// needed_features: which device features a case asks for, and when it is skipped, per API.
#include <gtest/gtest.h>

#include "runner/case_runner.hpp"

namespace asb::runner {
namespace {

model::Case with_apis(std::vector<model::Api> apis) {
    model::Case c;
    c.check.apis = std::move(apis);
    return c;
}

vk::Capabilities lavapipe_like() {
    vk::Capabilities c;
    c.acceleration_structure = c.ray_tracing_pipeline = true;
    c.ray_query = c.fragment_stores = c.vertex_stores = true;
    return c;
}

// The NVIDIA device measured here: ray-tracing pipelines, no ray query.
vk::Capabilities pipeline_only() {
    vk::Capabilities c = lavapipe_like();
    c.ray_query = false;
    return c;
}

TEST(NeededFeatures, EveryStageEnablesRayQueryAndItsStoreFeatureOnly) {
    std::string missing;
    auto f = needed_features(with_apis({model::Api::pipeline, model::Api::ray_query_raygen}), lavapipe_like(), missing);
    EXPECT_TRUE(missing.empty());
    EXPECT_TRUE(f.ray_query);
    EXPECT_FALSE(f.fragment_stores || f.vertex_stores);
    f = needed_features(with_apis({model::Api::ray_query_fragment, model::Api::ray_query_vertex}), lavapipe_like(),
                        missing);
    EXPECT_TRUE(missing.empty());
    EXPECT_TRUE(f.ray_query && f.fragment_stores && f.vertex_stores);
    f = needed_features(with_apis({model::Api::pipeline}), lavapipe_like(), missing);
    EXPECT_EQ(f, vk::DeviceFeatures{});
}

TEST(NeededFeatures, WithoutRayQueryAMixedCaseRunsItsPipelinePart) {
    std::string missing;
    auto f = needed_features(with_apis({model::Api::pipeline, model::Api::ray_query, model::Api::ray_query_fragment,
                                        model::Api::ray_query_closest_hit}),
                             pipeline_only(), missing);
    EXPECT_TRUE(missing.empty()) << missing;
    EXPECT_FALSE(f.ray_query || f.fragment_stores);
}

TEST(NeededFeatures, WithoutRayQueryAQueryOnlyCaseIsSkippedNamingEachStage) {
    std::string missing;
    needed_features(with_apis({model::Api::ray_query_vertex, model::Api::ray_query_closest_hit}), pipeline_only(),
                    missing);
    EXPECT_NE(missing.find("ray_query@vertex: ray query"), std::string::npos) << missing;
    EXPECT_NE(missing.find("ray_query@closest_hit: ray query"), std::string::npos) << missing;
}

TEST(NeededFeatures, AStageWithoutItsStoreFeatureIsSkippedAloneOrSkipsTheCase) {
    auto caps = lavapipe_like();
    caps.fragment_stores = false;
    std::string missing;
    auto f = needed_features(with_apis({model::Api::ray_query, model::Api::ray_query_fragment}), caps, missing);
    EXPECT_TRUE(missing.empty());
    EXPECT_TRUE(f.ray_query);
    EXPECT_FALSE(f.fragment_stores);
    needed_features(with_apis({model::Api::ray_query_fragment}), caps, missing);
    EXPECT_NE(missing.find("fragmentStoresAndAtomics"), std::string::npos) << missing;
}

TEST(NeededFeatures, AnOptionalVertexFormatTheDeviceLacksSkipsTheCase) {
    model::Case c = with_apis({model::Api::pipeline});
    model::Geometry g;
    g.name = "g";
    model::TriangleGeometry t;
    t.vertex_format = model::VertexFormat::r8g8b8a8_snorm;
    g.data = t;
    c.geometries = {g, g};
    auto caps = lavapipe_like();
    caps.vertex_formats = {static_cast<uint32_t>(model::VertexFormat::r32g32b32_sfloat)};
    std::string missing;
    needed_features(c, caps, missing);
    const std::string lack =
        "VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR for vertex format r8g8b8a8_snorm";
    ASSERT_NE(missing.find(lack), std::string::npos) << missing;
    EXPECT_EQ(missing.find(lack), missing.rfind(lack)) << "named once for two geometries: " << missing;
    caps.vertex_formats.push_back(static_cast<uint32_t>(model::VertexFormat::r8g8b8a8_snorm));
    needed_features(c, caps, missing);
    EXPECT_TRUE(missing.empty()) << missing;
}

TEST(NeededFeatures, QueryReadbackOfMaintenance1QueriesNeedsIt) {
    model::Case c = with_apis({model::Api::pipeline});
    c.check.query_readback = {model::StructureQuery::compacted_size, model::StructureQuery::serialization_size};
    auto caps = lavapipe_like();
    std::string missing;
    auto f = needed_features(c, caps, missing);
    EXPECT_TRUE(missing.empty()) << missing;
    EXPECT_FALSE(f.maintenance1);
    c.check.query_readback.push_back(model::StructureQuery::size);
    needed_features(c, caps, missing);
    EXPECT_NE(missing.find("VK_KHR_ray_tracing_maintenance1 (query_readback size)"), std::string::npos) << missing;
    caps.maintenance1 = true;
    f = needed_features(c, caps, missing);
    EXPECT_TRUE(missing.empty()) << missing;
    EXPECT_TRUE(f.maintenance1);
}

}  // namespace
}  // namespace asb::runner
