// harness/vulkan's resources on the device, against the specification's rules: buffers (usage,
// addresses, mapping, moves), uploads and downloads, the scratch pool's alignment, query pools
// and timestamps. Each test fails on any validation message (vulkan_fixture.hpp).
#include <cstring>
#include <stdexcept>
#include <vector>

#include "vulkan_fixture.hpp"

namespace asb {
namespace {

using testing::VulkanTest;

std::vector<std::byte> pattern(size_t n, uint8_t seed) {
    std::vector<std::byte> bytes(n);
    for (size_t i = 0; i < n; ++i) bytes[i] = static_cast<std::byte>((i * 131 + seed) & 0xFF);
    return bytes;
}

TEST(AlignUp, RoundsUpToMultiples) {
    EXPECT_EQ(vk::align_up(0, 256), 0u);
    EXPECT_EQ(vk::align_up(1, 256), 256u);
    EXPECT_EQ(vk::align_up(256, 256), 256u);
    EXPECT_EQ(vk::align_up(257, 256), 512u);
    EXPECT_EQ(vk::align_up(100, 3), 102u);
    EXPECT_EQ(vk::align_up(77, 0), 77u);  // no alignment asked
}

TEST_F(VulkanTest, BufferUsageAddressAndMapping) {
    vk::Buffer storage(device(), 1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    EXPECT_TRUE(storage);
    EXPECT_EQ(storage.size(), 1024u);
    // An address is queried only for VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT
    // (VUID-vkGetBufferDeviceAddress-pInfo-...-usage: the buffer must have been created with it).
    EXPECT_EQ(storage.address(), 0u);
    vk::Buffer addressed(device(), 4096,
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    EXPECT_NE(addressed.address(), 0u);
    vk::Buffer readback(device(), 64, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    EXPECT_NE(readback.mapped(), nullptr) << "a host-readback buffer is host visible and coherent, so mapped";
}

TEST_F(VulkanTest, BufferMovesTransferOwnership) {
    vk::Buffer a(device(), 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    const VkBuffer handle = a.handle();
    const VkDeviceAddress address = a.address();
    vk::Buffer b(std::move(a));
    EXPECT_FALSE(a);  // NOLINT(bugprone-use-after-move): the moved-from state is specified
    EXPECT_EQ(a.handle(), VK_NULL_HANDLE);
    EXPECT_EQ(b.handle(), handle);
    EXPECT_EQ(b.address(), address);
    vk::Buffer c(device(), 128, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    c = std::move(b);  // c's own buffer is destroyed here, b's is kept
    EXPECT_EQ(c.handle(), handle);
    EXPECT_EQ(c.size(), 256u);
    EXPECT_FALSE(b);  // NOLINT(bugprone-use-after-move)
    // Teardown destroys the device: a leaked buffer or memory would be a validation message.
}

TEST_F(VulkanTest, UploadAndDownloadRoundTrip) {
    for (size_t n : {size_t{16}, size_t{1000}, size_t{1} << 20}) {
        const auto bytes = pattern(n, static_cast<uint8_t>(n));
        vk::Buffer buffer(device(), n, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        vk::upload(device(), commands(), buffer, bytes);
        EXPECT_EQ(vk::download(device(), commands(), buffer), bytes) << n;
    }
    // At an offset: the bytes before it stay.
    vk::Buffer buffer(device(), 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    const auto zeros = std::vector<std::byte>(64, std::byte{0});
    vk::upload(device(), commands(), buffer, zeros);
    const auto tail = pattern(16, 7);
    vk::upload(device(), commands(), buffer, tail, 48);
    const auto back = vk::download(device(), commands(), buffer);
    EXPECT_TRUE(std::equal(back.begin(), back.begin() + 48, zeros.begin()));
    EXPECT_TRUE(std::equal(back.begin() + 48, back.end(), tail.begin()));
}

TEST_F(VulkanTest, MakeBufferWithPadsToSixteenBytes) {
    const auto three = pattern(3, 1);
    vk::Buffer small = vk::make_buffer_with(device(), commands(), three, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    EXPECT_GE(small.size(), 16u);
    const auto back = vk::download(device(), commands(), small);
    EXPECT_TRUE(std::equal(three.begin(), three.end(), back.begin()));
    const auto big = pattern(100, 2);
    vk::Buffer exact = vk::make_buffer_with(device(), commands(), big, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    EXPECT_GE(exact.size(), 100u);
    const auto back_big = vk::download(device(), commands(), exact);
    EXPECT_TRUE(std::equal(big.begin(), big.end(), back_big.begin()));
}

// VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03710: scratch addresses are multiples of
// minAccelerationStructureScratchOffsetAlignment. The pool grows to the largest request.
TEST_F(VulkanTest, ScratchPoolAlignmentAndPeak) {
    vk::Scratch scratch(device());
    const VkDeviceSize alignment = std::max<VkDeviceSize>(device().caps().min_scratch_offset_alignment, 1);
    EXPECT_EQ(scratch.peak(), 0u);
    const VkDeviceAddress first = scratch.reserve(1000);
    EXPECT_NE(first, 0u);
    EXPECT_EQ(first % alignment, 0u);
    EXPECT_EQ(scratch.peak(), 1000u);
    const VkDeviceAddress smaller = scratch.reserve(10);
    EXPECT_EQ(smaller, first) << "a smaller request reuses the pool";
    EXPECT_EQ(scratch.peak(), 1000u);
    const VkDeviceAddress grown = scratch.reserve(1 << 20);
    EXPECT_EQ(grown % alignment, 0u);
    EXPECT_EQ(scratch.peak(), VkDeviceSize{1} << 20);
}

TEST_F(VulkanTest, QueryPoolOfTimestamps) {
    ASSERT_GT(device().caps().timestamp_valid_bits, 0u) << "the queue has no timestamps";
    vk::QueryPool pool(device(), VK_QUERY_TYPE_TIMESTAMP, 4);
    EXPECT_EQ(pool.count(), 4u);
    VkCommandBuffer cmd = commands().begin();
    device().fn().vkCmdResetQueryPool(cmd, pool.handle(), 0, 4);
    for (uint32_t q = 0; q < 4; ++q)
        device().fn().vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool.handle(), q);
    commands().submit_and_wait("timestamps");
    const auto values = pool.results(0, 4);
    ASSERT_EQ(values.size(), 4u);
    const uint64_t mask = device().caps().timestamp_valid_bits >= 64
                              ? ~0ull
                              : (1ull << device().caps().timestamp_valid_bits) - 1;
    for (uint64_t v : values) EXPECT_EQ(v & ~mask, 0u) << "bits beyond timestampValidBits are zero";
    EXPECT_EQ(pool.results(1, 2).size(), 2u);
}

TEST_F(VulkanTest, TimestampsAroundWorkInSeconds) {
    ASSERT_GT(device().caps().timestamp_period, 0.0f);
    const VkDeviceSize size = VkDeviceSize{64} << 20;
    vk::Buffer buffer(device(), size, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    vk::Timestamps timestamps(device(), 3);
    VkCommandBuffer cmd = commands().begin();
    timestamps.reset(cmd);
    const uint32_t empty = timestamps.begin(cmd);
    timestamps.end(cmd, empty);
    const uint32_t fill = timestamps.begin(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT);
    device().fn().vkCmdFillBuffer(cmd, buffer.handle(), 0, VK_WHOLE_SIZE, 0x12345678u);
    timestamps.end(cmd, fill, VK_PIPELINE_STAGE_TRANSFER_BIT);
    commands().submit_and_wait("timestamps around a fill");
    EXPECT_EQ(timestamps.issued(), 4u) << "two timestamps an interval";
    const auto seconds = timestamps.seconds();
    ASSERT_EQ(seconds.size(), 2u);
    EXPECT_GE(seconds[empty], 0.0);
    EXPECT_GT(seconds[fill], 0.0) << "filling 64 MiB takes time";
    EXPECT_LT(seconds[fill], 60.0);
    // The fill reached the buffer.
    const auto back = vk::download(device(), commands(), buffer);
    uint32_t word = 0;
    std::memcpy(&word, back.data() + size - 4, 4);
    EXPECT_EQ(word, 0x12345678u);
    // A reset starts the intervals over (issued() counts every timestamp written); the pool holds
    // max_intervals intervals and no more.
    cmd = commands().begin();
    timestamps.reset(cmd);
    for (int i = 0; i < 3; ++i) timestamps.end(cmd, timestamps.begin(cmd));
    EXPECT_THROW(timestamps.begin(cmd), std::logic_error);
    commands().submit_and_wait("timestamps after reset");
    EXPECT_EQ(timestamps.seconds().size(), 3u);
    EXPECT_EQ(timestamps.issued(), 10u);
}

TEST_F(VulkanTest, DeviceMemoryTypesAndCapabilities) {
    const auto& caps = device().caps();
    EXPECT_FALSE(caps.device_name.empty());
    EXPECT_GT(caps.min_scratch_offset_alignment, 0u);
    // minAccelerationStructureScratchOffsetAlignment is a power of two (its limit type).
    EXPECT_EQ(caps.min_scratch_offset_alignment & (caps.min_scratch_offset_alignment - 1), 0u);
    EXPECT_GT(caps.shader_group_handle_size, 0u);
    EXPECT_EQ(caps.shader_group_base_alignment % caps.shader_group_handle_alignment, 0u);
    const uint32_t local = device().memory_type(~0u, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
    EXPECT_TRUE(device().memory_type_flags(local) & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    EXPECT_THROW(device().memory_type(0u, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0), std::exception);
}

}  // namespace
}  // namespace asb
