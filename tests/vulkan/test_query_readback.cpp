// vk::read_back_queries on the device: every acceleration-structure query read through
// vkGetQueryPoolResults and vkCmdCopyQueryPoolResults in all 16 modes, against the single 64-bit
// read of the builder, with the layout of the specification's "Query Operation" section. Each
// test fails on any validation message (vulkan_fixture.hpp).
#include <cstring>
#include <set>

#include "scene_builders.hpp"
#include "vulkan/as_builder.hpp"
#include "vulkan/query_readback.hpp"
#include "structures_fixture.hpp"

namespace asb {
namespace {

constexpr uint32_t allow_compaction = VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_COMPACTION_BIT_KHR;

class QueryReadbackTest : public testing::StructuresTest {
  protected:
    scene::Scene make_test_scene() const override {
        return testing::make_scene({{testing::grid(8, 8, 8.0f)}, {testing::grid(2, 2, 4.0f, 1.0f)}},
                                   {testing::instance(0), testing::instance(1), testing::instance(0)});
    }
    vk::DeviceFeatures features(const vk::Capabilities& caps) const override {
        vk::DeviceFeatures f;
        f.maintenance1 = caps.maintenance1;
        return f;
    }
    // lavapipe 25.0 reports an acceleration-structure query that was reset and never written as
    // available (availability 1), where vkCmdResetQueryPool makes it unavailable (R7.11): the
    // driver bug api.query_readback keeps as its expected failure there. Asserted as found, so that
    // a fixed lavapipe shows here too.
    bool unwritten_reads_available() {
        return device().caps().driver_name == "llvmpipe" && device().caps().driver_version.rfind("25.0", 0) == 0;
    }

    // Every mode read `expected` for each query, with availability words where asked, and
    // touched no pattern byte; the unwritten query reads as unavailable.
    void expect_consistent(const vk::QueryReadback& rb, const std::vector<uint64_t>& expected) {
        ASSERT_EQ(rb.reads.size(), 16u);
        for (const auto& read : rb.reads) {
            SCOPED_TRACE(read.mode.name());
            EXPECT_EQ(read.result, VK_SUCCESS);
            EXPECT_EQ(read.values, expected);  // small values: 32-bit reads neither wrap nor saturate
            EXPECT_EQ(read.availability.size(), read.mode.availability ? expected.size() : 0u);
            for (uint64_t a : read.availability) EXPECT_NE(a, 0u);
            EXPECT_EQ(read.bytes_changed, 0u);
        }
        ASSERT_EQ(rb.unavailable.size(), 2u);
        for (const auto& read : rb.unavailable) {
            SCOPED_TRACE("unwritten " + read.mode.name());
            EXPECT_TRUE(read.result == VK_NOT_READY || read.result == VK_SUCCESS) << read.result;
            ASSERT_EQ(read.availability.size(), 1u);
            if (unwritten_reads_available())
                EXPECT_NE(read.availability[0], 0u) << "lavapipe now reports the unwritten query unavailable";
            else
                EXPECT_EQ(read.availability[0], 0u);
            EXPECT_EQ(read.bytes_changed, 0u);
        }
    }
};

TEST(QueryReadMode, SixteenDistinctModesWithTheirFlags) {
    const auto modes = vk::all_query_read_modes();
    ASSERT_EQ(modes.size(), 16u);
    std::set<std::string> names;
    for (const auto& m : modes) {
        names.insert(m.name());
        EXPECT_EQ((m.flags() & VK_QUERY_RESULT_64_BIT) != 0, m.bits64);
        EXPECT_EQ((m.flags() & VK_QUERY_RESULT_WAIT_BIT) != 0, m.wait);
        EXPECT_EQ((m.flags() & VK_QUERY_RESULT_WITH_AVAILABILITY_BIT) != 0, m.availability);
        EXPECT_EQ(m.flags() & VK_QUERY_RESULT_PARTIAL_BIT, 0u);
    }
    EXPECT_EQ(names.size(), 16u);
    EXPECT_EQ(vk::QueryReadMode({true, true, false, true}).name(), "copy/64/-/availability");
    // The fill pattern differs between neighbouring bytes, so a shifted write shows.
    for (size_t i = 0; i + 1 < 64; ++i) EXPECT_NE(vk::query_fill_byte(i), vk::query_fill_byte(i + 1)) << i;
}

TEST_F(QueryReadbackTest, CompactedSizeOfTwoBlasesAgreesInEveryMode) {
    VkDeviceSize size_a = 0, size_b = 0;
    const auto& a = built(0, allow_compaction, &size_a);
    const auto& b = built(1, allow_compaction, &size_b);
    const auto type = VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR;
    const std::vector<uint64_t> single = {builder().query(a, type), builder().query(b, type)};
    const auto rb = vk::read_back_queries(device(), commands(), {&a, &b}, type);
    EXPECT_EQ(rb.type, type);
    expect_consistent(rb, single);
    EXPECT_GT(single[0], 0u);
    EXPECT_LE(single[0], size_a);
    EXPECT_LE(single[1], size_b);
}

TEST_F(QueryReadbackTest, SerializationSizeMatchesTheSerializedHeader) {
    const auto& a = built(0, 0);
    const auto rb = vk::read_back_queries(device(), commands(), {&a},
                                          VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_SIZE_KHR);
    const auto serialized = builder().serialize(a);
    expect_consistent(rb, {serialized.header.serialized_size});
    EXPECT_EQ(serialized.memory.size, serialized.header.serialized_size);
}

TEST_F(QueryReadbackTest, Maintenance1SizeAndBottomLevelPointers) {
    if (!device().caps().maintenance1) GTEST_SKIP() << "device lacks VK_KHR_ray_tracing_maintenance1";
    VkDeviceSize blas_size = 0, tlas_size = 0;
    const auto& a = built(0, 0, &blas_size);
    built(1, 0);
    const auto& tlas = built(-1, 0, &tlas_size);
    const auto sizes = vk::read_back_queries(device(), commands(), {&a, &tlas}, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SIZE_KHR);
    const std::vector<uint64_t> single = {builder().query(a, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SIZE_KHR),
                                          builder().query(tlas, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SIZE_KHR)};
    expect_consistent(sizes, single);
    EXPECT_GT(single[0], 0u);
    EXPECT_LE(single[0], blas_size);
    EXPECT_LE(single[1], tlas_size);
    // The pointer count is the header's handle count (spec, the serialized header).
    const auto pointers = vk::read_back_queries(device(), commands(), {&tlas},
                                                VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_BOTTOM_LEVEL_POINTERS_KHR);
    const auto serialized = builder().serialize(tlas);
    expect_consistent(pointers, {serialized.header.blas_handles.size()});
}

}  // namespace
}  // namespace asb
