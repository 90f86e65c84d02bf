#include "vulkan/resources.hpp"

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace asb::vk {

VkDeviceSize align_up(VkDeviceSize value, VkDeviceSize alignment) {
    return alignment == 0 ? value : (value + alignment - 1) / alignment * alignment;
}

Buffer::Buffer(Device& device, VkDeviceSize size, VkBufferUsageFlags usage, bool host_readback)
    : device_(&device), size_(size) {
    const auto& fn = device.fn();
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(fn.vkCreateBuffer(device.handle(), &info, nullptr, &buffer_), "vkCreateBuffer");
    VkMemoryRequirements req;
    fn.vkGetBufferMemoryRequirements(device.handle(), buffer_, &req);
    uint32_t type =
        host_readback
            ? device.memory_type(req.memoryTypeBits,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                 VK_MEMORY_PROPERTY_HOST_CACHED_BIT)
            : device.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
    bool wants_address = (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) != 0;
    flags.flags = wants_address ? VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT : 0;
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.pNext = &flags;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    VkResult r = fn.vkAllocateMemory(device.handle(), &alloc, nullptr, &memory_);
    if (r != VK_SUCCESS) {
        fn.vkDestroyBuffer(device.handle(), buffer_, nullptr);
        buffer_ = VK_NULL_HANDLE;
        throw VulkanError(r, "vkAllocateMemory of " + std::to_string(req.size) + " bytes");
    }
    device.bytes_allocated += req.size;
    check(fn.vkBindBufferMemory(device.handle(), buffer_, memory_, 0), "vkBindBufferMemory");
    VkMemoryPropertyFlags props = device.memory_type_flags(type);
    if ((props & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && (props & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT))
        check(fn.vkMapMemory(device.handle(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
    if (wants_address) {
        VkBufferDeviceAddressInfo ai{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
        ai.buffer = buffer_;
        address_ = fn.vkGetBufferDeviceAddress(device.handle(), &ai);
    }
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        this->~Buffer();
        device_ = std::exchange(o.device_, nullptr);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        size_ = std::exchange(o.size_, 0);
        address_ = std::exchange(o.address_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
    }
    return *this;
}

Buffer::~Buffer() {
    if (!device_) return;
    const auto& fn = device_->fn();
    if (buffer_) fn.vkDestroyBuffer(device_->handle(), buffer_, nullptr);
    if (memory_) fn.vkFreeMemory(device_->handle(), memory_, nullptr);
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    device_ = nullptr;
}

Commands::Commands(Device& device) : device_(device) {
    const auto& fn = device.fn();
    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool.queueFamilyIndex = device.queue_family();
    check(fn.vkCreateCommandPool(device.handle(), &pool, nullptr, &pool_), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    check(fn.vkAllocateCommandBuffers(device.handle(), &alloc, &cmd_), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(fn.vkCreateFence(device.handle(), &fence, nullptr, &fence_), "vkCreateFence");
}

Commands::~Commands() {
    const auto& fn = device_.fn();
    if (fence_) fn.vkDestroyFence(device_.handle(), fence_, nullptr);
    if (pool_) fn.vkDestroyCommandPool(device_.handle(), pool_, nullptr);
}

VkCommandBuffer Commands::begin() {
    VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(device_.fn().vkBeginCommandBuffer(cmd_, &info), "vkBeginCommandBuffer");
    return cmd_;
}

void Commands::submit_and_wait(const char* what) {
    const auto& fn = device_.fn();
    check(fn.vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    const auto begin = std::chrono::steady_clock::now();
    check(fn.vkQueueSubmit(device_.queue(), 1, &submit, fence_), what);
    check(fn.vkWaitForFences(device_.handle(), 1, &fence_, VK_TRUE, UINT64_MAX), what);
    device_.note_submission(begin, std::chrono::steady_clock::now());
    check(fn.vkResetFences(device_.handle(), 1, &fence_), "vkResetFences");
    check(fn.vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
}

void upload(Device& device, Commands& commands, Buffer& dst, std::span<const std::byte> bytes,
            VkDeviceSize offset) {
    if (bytes.empty()) return;
    if (offset + bytes.size() > dst.size()) throw std::logic_error("upload past the end of a buffer");
    if (dst.mapped()) {
        std::memcpy(static_cast<std::byte*>(dst.mapped()) + offset, bytes.data(), bytes.size());
        return;
    }
    Buffer staging(device, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    std::memcpy(staging.mapped(), bytes.data(), bytes.size());
    VkCommandBuffer cmd = commands.begin();
    VkBufferCopy region{0, offset, bytes.size()};
    device.fn().vkCmdCopyBuffer(cmd, staging.handle(), dst.handle(), 1, &region);
    commands.submit_and_wait("vkQueueSubmit (upload)");
}

std::vector<std::byte> download(Device& device, Commands& commands, const Buffer& src) {
    std::vector<std::byte> out(src.size());
    if (src.mapped()) {
        std::memcpy(out.data(), src.mapped(), out.size());
        return out;
    }
    Buffer staging(device, src.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    VkCommandBuffer cmd = commands.begin();
    VkBufferCopy region{0, 0, src.size()};
    device.fn().vkCmdCopyBuffer(cmd, src.handle(), staging.handle(), 1, &region);
    commands.submit_and_wait("vkQueueSubmit (download)");
    std::memcpy(out.data(), staging.mapped(), out.size());
    return out;
}

Buffer make_buffer_with(Device& device, Commands& commands, std::span<const std::byte> bytes,
                        VkBufferUsageFlags usage) {
    Buffer b(device, std::max<VkDeviceSize>(align_up(bytes.size(), 16), 16), usage);
    upload(device, commands, b, bytes);
    return b;
}

QueryPool::QueryPool(Device& device, VkQueryType type, uint32_t count) : device_(device), count_(count) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = type;
    info.queryCount = count;
    check(device.fn().vkCreateQueryPool(device.handle(), &info, nullptr, &pool_), "vkCreateQueryPool");
}

QueryPool::~QueryPool() {
    if (pool_) device_.fn().vkDestroyQueryPool(device_.handle(), pool_, nullptr);
}

std::vector<uint64_t> QueryPool::results(uint32_t first, uint32_t n) const {
    std::vector<uint64_t> out(n);
    if (n == 0) return out;
    check(device_.fn().vkGetQueryPoolResults(device_.handle(), pool_, first, n, n * sizeof(uint64_t),
                                             out.data(), sizeof(uint64_t),
                                             VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
    return out;
}

Timestamps::Timestamps(Device& device, uint32_t max_intervals)
    : device_(device), pool_(device, VK_QUERY_TYPE_TIMESTAMP, 2 * max_intervals) {}

void Timestamps::reset(VkCommandBuffer cmd) {
    device_.fn().vkCmdResetQueryPool(cmd, pool_.handle(), 0, pool_.count());
    used_ = 0;
}

uint32_t Timestamps::begin(VkCommandBuffer cmd, VkPipelineStageFlags stage) {
    if (2 * (used_ + 1) > pool_.count())
        throw std::logic_error("more timestamp intervals than the pool holds");
    device_.fn().vkCmdWriteTimestamp(cmd, static_cast<VkPipelineStageFlagBits>(stage), pool_.handle(),
                                     2 * used_);
    ++issued_;
    return used_++;
}

void Timestamps::end(VkCommandBuffer cmd, uint32_t interval, VkPipelineStageFlags stage) {
    device_.fn().vkCmdWriteTimestamp(cmd, static_cast<VkPipelineStageFlagBits>(stage), pool_.handle(),
                                     2 * interval + 1);
    ++issued_;
}

std::vector<double> Timestamps::seconds() const {
    auto raw = pool_.results(0, 2 * used_);
    const auto& caps = device_.caps();
    uint64_t mask = caps.timestamp_valid_bits >= 64 ? ~0ull : ((1ull << caps.timestamp_valid_bits) - 1);
    std::vector<double> out(used_);
    for (uint32_t i = 0; i < used_; ++i) {
        uint64_t ticks = ((raw[2 * i + 1] & mask) - (raw[2 * i] & mask)) & mask;  // wraps within valid bits
        out[i] = static_cast<double>(ticks) * caps.timestamp_period * 1e-9;
    }
    return out;
}

void barrier(Device& device, VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    device.fn().vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

}  // namespace asb::vk
