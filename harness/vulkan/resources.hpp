// RAII wrappers for the Vulkan objects the suite creates, and the few operations on them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "vulkan/context.hpp"

namespace asb::vk {

// A buffer with its own memory. Device-local; mapped when that memory is host-visible
// (lavapipe, resizable BAR); otherwise uploads and downloads go through a staging copy.
class Buffer {
  public:
    Buffer() = default;
    Buffer(Device& device, VkDeviceSize size, VkBufferUsageFlags usage, bool host_readback = false);
    ~Buffer();
    Buffer(Buffer&& o) noexcept { *this = std::move(o); }
    Buffer& operator=(Buffer&& o) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    VkDeviceAddress address() const { return address_; }
    void* mapped() const { return mapped_; }
    explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

  private:
    Device* device_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    VkDeviceAddress address_ = 0;
    void* mapped_ = nullptr;
};

// A command pool with one primary command buffer, recorded and submitted synchronously.
class Commands {
  public:
    explicit Commands(Device& device);
    ~Commands();
    Commands(const Commands&) = delete;
    Commands& operator=(const Commands&) = delete;

    VkCommandBuffer begin();
    // Ends, submits, waits for completion (fence), and resets for the next use.
    void submit_and_wait(const char* what);

  private:
    Device& device_;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
};

// Copies bytes into / out of a buffer, through staging when it is not mapped.
void upload(Device& device, Commands& commands, Buffer& dst, std::span<const std::byte> bytes,
            VkDeviceSize offset = 0);
std::vector<std::byte> download(Device& device, Commands& commands, const Buffer& src);
// A buffer holding `bytes` (padded to at least 16 bytes), with the given usage.
Buffer make_buffer_with(Device& device, Commands& commands, std::span<const std::byte> bytes,
                        VkBufferUsageFlags usage);

// A query pool of one type, reset on the command buffer before use.
class QueryPool {
  public:
    QueryPool(Device& device, VkQueryType type, uint32_t count);
    ~QueryPool();
    QueryPool(const QueryPool&) = delete;
    QueryPool& operator=(const QueryPool&) = delete;
    VkQueryPool handle() const { return pool_; }
    uint32_t count() const { return count_; }
    // Results as 64-bit values, waiting for availability.
    std::vector<uint64_t> results(uint32_t first, uint32_t n) const;

  private:
    Device& device_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t count_ = 0;
};

// Pairs of GPU timestamps around device work, converted to seconds with the device's period
// and valid bits.
class Timestamps {
  public:
    Timestamps(Device& device, uint32_t max_intervals);
    void reset(VkCommandBuffer cmd);
    // Returns the interval index; call end(cmd, index) after the work.
    uint32_t begin(VkCommandBuffer cmd, VkPipelineStageFlags stage = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    void end(VkCommandBuffer cmd, uint32_t interval,
             VkPipelineStageFlags stage = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    std::vector<double> seconds() const;  // one per interval begun since reset
    uint32_t issued() const { return issued_; }

  private:
    Device& device_;
    QueryPool pool_;
    uint32_t used_ = 0;
    uint32_t issued_ = 0;
};

// A full memory barrier between the given stages (used between dependent builds and traces).
void barrier(Device& device, VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

VkDeviceSize align_up(VkDeviceSize value, VkDeviceSize alignment);

}  // namespace asb::vk
