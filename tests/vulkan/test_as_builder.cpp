// vk::AsBuilder on the device: build, update, batched builds, property queries, compaction,
// clone copies and serialization, with the sizes and results the specification prescribes.
// Each test fails on any validation message (vulkan_fixture.hpp).
#include <cstring>
#include <set>

#include "scene_builders.hpp"
#include "vulkan/as_builder.hpp"
#include "structures_fixture.hpp"

namespace asb {
namespace {

constexpr uint32_t allow_update = VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_UPDATE_BIT_KHR;
constexpr uint32_t allow_compaction = VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_COMPACTION_BIT_KHR;
// The serialized header (spec, "Acceleration Structure Serialization" under
// vkCmdCopyAccelerationStructureToMemoryKHR): driverUUID, compatibility UUID, the serialized
// size, the deserialized size and the count of bottom-level handles that follow, 64 bits each.
constexpr size_t header_bytes = 2 * VK_UUID_SIZE + 3 * 8;
constexpr size_t header_handle_count_offset = 2 * VK_UUID_SIZE + 16;

class AsBuilderTest : public testing::StructuresTest {
  protected:
    scene::Scene make_test_scene() const override {
        return testing::make_scene({{testing::grid(8, 8, 8.0f)}, {testing::grid(4, 4, 4.0f, 1.0f)}},
                                   {testing::instance(0), testing::instance(1)});
    }
    vk::AccelerationStructure& built_blas(size_t index, uint32_t flags) { return built(static_cast<int>(index), flags); }

    std::vector<std::byte> serialized_bytes(const vk::AccelerationStructure& structure) {
        vk::SerializedMemory memory = builder().serialization_memory(structure);
        builder().run_once(builder().serialize_command(structure, memory));
        auto bytes = vk::download(device(), commands(), memory.buffer);
        return {bytes.begin() + static_cast<long>(memory.offset),
                bytes.begin() + static_cast<long>(memory.offset + memory.size)};
    }
};

TEST_F(AsBuilderTest, BlasInputsSizesAndBuild) {
    const auto inputs = vk::make_blas_inputs(device(), commands(), scene_.blases[0].built, 0);
    EXPECT_EQ(inputs.type, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR);
    ASSERT_EQ(inputs.geometries.size(), 1u);
    ASSERT_EQ(inputs.ranges.size(), 1u);
    EXPECT_EQ(inputs.ranges[0].primitiveCount, 8u * 8u * 2u);
    EXPECT_EQ(inputs.primitive_count, 128u);
    EXPECT_EQ(inputs.geometries[0].geometryType, VK_GEOMETRY_TYPE_TRIANGLES_KHR);
    EXPECT_NE(inputs.geometries[0].geometry.triangles.vertexData.deviceAddress, 0u);
    const vk::BuildSizes sizes = vk::query_build_sizes(device(), inputs);
    EXPECT_GT(sizes.acceleration_structure, 0u);
    EXPECT_GT(sizes.build_scratch, 0u);
    vk::AccelerationStructure& blas = built_blas(0, 0);
    EXPECT_TRUE(blas);
    EXPECT_NE(blas.address(), 0u);
    EXPECT_EQ(blas.size(), sizes.acceleration_structure);
    EXPECT_EQ(blas.type(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR);
    EXPECT_GE(scratch().peak(), sizes.build_scratch);
    // Repeated in one submission: one time per repetition.
    vk::AccelerationStructure again(device(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                                    sizes.acceleration_structure);
    const auto times = builder().run(
        builder().build_command(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, again), 3);
    ASSERT_EQ(times.device_seconds.size(), 3u);
    for (double t : times.device_seconds) EXPECT_GE(t, 0.0);
}

// RAII: a moved structure keeps its handle and address; the moved-from one is empty; the device's
// destruction at the end of the test reports any structure or buffer left alive.
TEST_F(AsBuilderTest, StructuresMoveTheirOwnership) {
    vk::AccelerationStructure a(device(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, 4096);
    ASSERT_TRUE(a);
    const VkAccelerationStructureKHR handle = a.handle();
    const VkDeviceAddress address = a.address();
    EXPECT_NE(address, 0u);
    vk::AccelerationStructure b(std::move(a));
    EXPECT_FALSE(a);  // NOLINT(bugprone-use-after-move): the moved-from state is specified
    EXPECT_EQ(b.handle(), handle);
    EXPECT_EQ(b.address(), address);
    EXPECT_EQ(b.size(), 4096u);
    vk::AccelerationStructure c(device(), VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, 4096);
    c = std::move(b);  // c's own structure is destroyed here
    EXPECT_EQ(c.handle(), handle);
    EXPECT_EQ(c.type(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR);
}

TEST_F(AsBuilderTest, UpdateInPlaceAndIntoAnother) {
    vk::AccelerationStructure& blas = built_blas(0, allow_update);
    const auto& inputs = last_inputs();
    const vk::BuildSizes sizes = vk::query_build_sizes(device(), inputs);
    // An update may write its source (srcAccelerationStructure == dstAccelerationStructure).
    EXPECT_GE(builder().build(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR, &blas, blas), 0.0);
    vk::AccelerationStructure other(device(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                                    sizes.acceleration_structure);
    EXPECT_GE(builder().build(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR, &blas, other), 0.0);
}

TEST_F(AsBuilderTest, BatchedBuildsInOneCallAndApart) {
    for (bool one_call : {true, false}) {
        std::vector<vk::BuildInputs> inputs;
        for (size_t b = 0; b < 2; ++b)
            inputs.push_back(vk::make_blas_inputs(device(), commands(), scene_.blases[b].built, 0));
        std::vector<vk::AccelerationStructure> dsts;
        for (const auto& in : inputs)
            dsts.emplace_back(device(), VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                              vk::query_build_sizes(device(), in).acceleration_structure);
        const auto command = builder().batched_build_command({&inputs[0], &inputs[1]}, {&dsts[0], &dsts[1]}, one_call);
        EXPECT_GE(builder().run_once(command), 0.0);
        EXPECT_NE(dsts[0].address(), dsts[1].address());
        // Each build had its own scratch region, each aligned: the pool held both at once.
        const VkDeviceSize alignment = std::max<VkDeviceSize>(device().caps().min_scratch_offset_alignment, 1);
        VkDeviceSize both = 0;
        for (const auto& in : inputs) both += vk::align_up(vk::query_build_sizes(device(), in).build_scratch, alignment);
        EXPECT_GE(scratch().peak(), both);
    }
    EXPECT_THROW(builder().batched_build_command({}, {nullptr}, true), std::logic_error);
}

TEST_F(AsBuilderTest, CompactionToTheQueriedSize) {
    vk::AccelerationStructure& blas = built_blas(0, allow_compaction);
    const VkDeviceSize compacted =
        builder().query(blas, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR);
    EXPECT_GT(compacted, 0u);
    EXPECT_LE(compacted, blas.size()) << "a compacted copy no larger than its source";
    vk::CopiedStructure copy = builder().compact(blas, compacted);
    EXPECT_TRUE(copy.structure);
    EXPECT_EQ(copy.structure.size(), compacted);
    EXPECT_GE(copy.device_seconds, 0.0);
    // The timer is asked for the operation by name.
    std::string asked;
    vk::CopiedStructure timed = builder().compact(blas, compacted, [&](const char* op, const vk::RepeatedCommand& c) {
        asked = op;
        return builder().run_once(c);
    });
    EXPECT_EQ(asked, "compact");
    EXPECT_TRUE(timed.structure);
}

TEST_F(AsBuilderTest, CloneCopySerializesForTheSameDriver) {
    vk::AccelerationStructure& blas = built_blas(0, 0);
    vk::AccelerationStructure clone(device(), blas.type(), blas.size());
    EXPECT_GE(builder().run_once(builder().copy_command(blas, clone, VK_COPY_ACCELERATION_STRUCTURE_MODE_CLONE_KHR)),
              0.0);
    const auto original = serialized_bytes(blas), copied = serialized_bytes(clone);
    ASSERT_GE(original.size(), header_bytes);
    ASSERT_GE(copied.size(), header_bytes);
    // The same driverUUID and compatibility UUID in both headers.
    EXPECT_EQ(std::memcmp(original.data(), copied.data(), 2 * VK_UUID_SIZE), 0);
}

TEST_F(AsBuilderTest, SerializationHeaderAndRoundTrip) {
    vk::AccelerationStructure& blas = built_blas(0, 0);
    const VkDeviceSize size = builder().query(blas, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_SIZE_KHR);
    EXPECT_GE(size, header_bytes);
    const auto bytes = serialized_bytes(blas);
    ASSERT_EQ(bytes.size(), size);
    // lavapipe 25.0 writes its Mesa version string where the spec puts driverUUID: the expected
    // failure api.serialization of baselines/lavapipe-25.0.7.json. Elsewhere the header must match.
    const bool known_header_bug = device().caps().driver_name.find("llvmpipe") != std::string::npos;
    if (!known_header_bug)
        EXPECT_EQ(std::memcmp(bytes.data(), device().caps().driver_uuid, VK_UUID_SIZE), 0)
            << "the header starts with the device's driverUUID";
    uint64_t total = 0, handles = 0;
    std::memcpy(&total, bytes.data() + 2 * VK_UUID_SIZE, 8);
    std::memcpy(&handles, bytes.data() + header_handle_count_offset, 8);
    EXPECT_EQ(total, size) << "the header's serialized size is the queried one";
    EXPECT_EQ(handles, 0u) << "a BLAS refers to no bottom-level structures";
    const vk::SerializationResult round = builder().serialize_round_trip(blas);
    EXPECT_EQ(round.serialized_size, size);
    EXPECT_EQ(round.header_driver_uuid_matches, !known_header_bug);
    EXPECT_TRUE(round.header_size_matches);
    EXPECT_TRUE(round.compatible) << "data serialized by this device is compatible with it";
    EXPECT_TRUE(round.deserialized);
    EXPECT_GE(round.serialize_seconds, 0.0);
    EXPECT_GE(round.deserialize_seconds, 0.0);
}

TEST_F(AsBuilderTest, TlasOverTwoBlasesBuildsAndSerializes) {
    vk::AccelerationStructure& a = built_blas(0, 0);
    vk::AccelerationStructure& b = built_blas(1, 0);
    vk::BuildInputs tlas_inputs =
        vk::make_tlas_inputs(device(), commands(), scene_.tlas.instances, {a.address(), b.address()}, 0);
    EXPECT_EQ(tlas_inputs.type, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR);
    ASSERT_EQ(tlas_inputs.ranges.size(), 1u);
    EXPECT_EQ(tlas_inputs.ranges[0].primitiveCount, 2u);
    const vk::BuildSizes sizes = vk::query_build_sizes(device(), tlas_inputs);
    vk::AccelerationStructure tlas(device(), VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, sizes.acceleration_structure);
    EXPECT_GE(builder().build(tlas_inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, tlas), 0.0);
    // A TLAS's handle count is implementation-dependent (spec, the serialized header); the handles
    // follow the header, 8 bytes each, within the serialized size.
    const auto bytes = serialized_bytes(tlas);
    ASSERT_GE(bytes.size(), header_bytes);
    uint64_t total = 0, handles = 0;
    std::memcpy(&total, bytes.data() + 2 * VK_UUID_SIZE, 8);
    std::memcpy(&handles, bytes.data() + header_handle_count_offset, 8);
    EXPECT_EQ(total, bytes.size());
    EXPECT_GE(bytes.size(), header_bytes + 8 * handles);
    // New instance data in place, then a rebuild.
    auto moved = scene_.tlas.instances;
    moved[1].transform[3] = 20;
    vk::update_tlas_instances(device(), commands(), tlas_inputs, moved, {a.address(), b.address()});
    EXPECT_GE(builder().build(tlas_inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, tlas), 0.0);
}

}  // namespace
}  // namespace asb
