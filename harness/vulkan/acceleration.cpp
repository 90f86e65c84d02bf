#include "vulkan/acceleration.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "model/spec_widths.hpp"

namespace asb::vk {
namespace {

constexpr VkBufferUsageFlags input_usage =
    VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
    VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;

std::span<const std::byte> bytes_of(const std::vector<std::byte>& v) {
    return {v.data(), v.size()};
}

VkAccelerationStructureInstanceKHR to_vk_instance(const scene::Instance& in,
                                                  const std::vector<VkDeviceAddress>& blas_addresses) {
    VkAccelerationStructureInstanceKHR out{};
    std::memcpy(out.transform.matrix, in.transform.data(), sizeof(out.transform.matrix));
    out.instanceCustomIndex = in.custom_index & model::instance_custom_index_mask;
    out.mask = in.mask & model::instance_mask_mask;
    out.instanceShaderBindingTableRecordOffset = in.sbt_offset & model::instance_sbt_offset_mask;
    out.flags = in.flags & model::instance_flags_mask;
    out.accelerationStructureReference = in.blas < 0 ? 0 : blas_addresses.at(static_cast<size_t>(in.blas));
    return out;
}

// The instance records; `reversed`: instance i in slot n-1-i (the arrayOfPointers layout).
std::vector<std::byte> instance_bytes(const std::vector<scene::Instance>& instances,
                                      const std::vector<VkDeviceAddress>& blas_addresses, bool reversed) {
    std::vector<std::byte> bytes(instances.size() * sizeof(VkAccelerationStructureInstanceKHR));
    for (size_t i = 0; i < instances.size(); ++i) {
        auto vi = to_vk_instance(instances[i], blas_addresses);
        const size_t slot = reversed ? instances.size() - 1 - i : i;
        std::memcpy(bytes.data() + slot * sizeof vi, &vi, sizeof vi);
    }
    return bytes;
}

VkBuildAccelerationStructureFlagsKHR vk_build_flags(uint32_t flags) {
    // model::build_flag values are VkBuildAccelerationStructureFlagBitsKHR values.
    return static_cast<VkBuildAccelerationStructureFlagsKHR>(flags);
}

}  // namespace

AccelerationStructure::AccelerationStructure(Device& device, VkAccelerationStructureTypeKHR type,
                                             VkDeviceSize size)
    : device_(&device),
      buffer_(
          device, std::max<VkDeviceSize>(size, 256),
          VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT),
      type_(type),
      size_(size) {
    create(device, buffer_.handle(), 0);
}

AccelerationStructure::AccelerationStructure(Device& device, VkAccelerationStructureTypeKHR type, VkDeviceSize size,
                                             std::shared_ptr<Buffer> shared, VkDeviceSize offset)
    : device_(&device), shared_(std::move(shared)), type_(type), size_(size) {
    if (offset % 256 != 0 || offset + size > shared_->size())
        throw std::logic_error("a structure outside its shared buffer or at an offset not a multiple of 256");
    create(device, shared_->handle(), offset);
}

void AccelerationStructure::create(Device& device, VkBuffer buffer, VkDeviceSize offset) {
    VkAccelerationStructureCreateInfoKHR info{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
    info.buffer = buffer;
    info.offset = offset;  // a multiple of 256 (VUID-VkAccelerationStructureCreateInfoKHR-offset-03734)
    info.size = size_;
    info.type = type_;
    check(device.fn().vkCreateAccelerationStructureKHR(device.handle(), &info, nullptr, &handle_),
          "vkCreateAccelerationStructureKHR");
    VkAccelerationStructureDeviceAddressInfoKHR ai{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
    ai.accelerationStructure = handle_;
    address_ = device.fn().vkGetAccelerationStructureDeviceAddressKHR(device.handle(), &ai);
}

AccelerationStructure& AccelerationStructure::operator=(AccelerationStructure&& o) noexcept {
    if (this != &o) {
        this->~AccelerationStructure();
        device_ = std::exchange(o.device_, nullptr);
        buffer_ = std::move(o.buffer_);
        shared_ = std::move(o.shared_);
        handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
        type_ = o.type_;
        address_ = std::exchange(o.address_, 0);
        size_ = std::exchange(o.size_, 0);
    }
    return *this;
}

AccelerationStructure::~AccelerationStructure() {
    if (device_ && handle_)
        device_->fn().vkDestroyAccelerationStructureKHR(device_->handle(), handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
    buffer_ = Buffer();
    shared_.reset();
    device_ = nullptr;
}

BuildInputs make_blas_inputs(Device& device, Commands& commands, const scene::BlasState& state,
                             uint32_t build_flags) {
    BuildInputs in;
    in.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
    in.flags = vk_build_flags(build_flags);
    in.buffers.reserve(state.geometries.size() * 3);
    for (const auto& g : state.geometries) {
        VkAccelerationStructureGeometryKHR vg{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
        vg.flags = static_cast<VkGeometryFlagsKHR>(g.flags);
        if (g.is_triangles) {
            const auto& t = g.triangles;
            vg.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
            auto& tri = vg.geometry.triangles;
            tri.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
            tri.vertexFormat = static_cast<VkFormat>(t.vertex_format);
            tri.vertexStride = t.vertex_stride;
            tri.maxVertex = t.vertex_count > 0 ? t.vertex_count - 1 : 0;
            tri.indexType = static_cast<VkIndexType>(t.index_type);
            in.buffers.push_back(make_buffer_with(device, commands, bytes_of(t.vertex_bytes), input_usage));
            tri.vertexData.deviceAddress = in.buffers.back().address();
            if (t.index_type != model::IndexType::none) {
                in.buffers.push_back(
                    make_buffer_with(device, commands, bytes_of(t.index_bytes), input_usage));
                tri.indexData.deviceAddress = in.buffers.back().address();
            }
            if (!t.transform_bytes.empty()) {
                in.buffers.push_back(
                    make_buffer_with(device, commands, bytes_of(t.transform_bytes), input_usage));
                tri.transformData.deviceAddress = in.buffers.back().address();
            }
        } else {
            vg.geometryType = VK_GEOMETRY_TYPE_AABBS_KHR;
            auto& aabbs = vg.geometry.aabbs;
            aabbs.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_AABBS_DATA_KHR;
            aabbs.stride = g.aabbs.stride;
            in.buffers.push_back(
                make_buffer_with(device, commands, bytes_of(g.aabbs.aabb_bytes), input_usage));
            aabbs.data.deviceAddress = in.buffers.back().address();
        }
        in.geometries.push_back(vg);
        in.ranges.push_back({g.primitive_count, g.primitive_offset, g.first_vertex, g.transform_offset});
        in.primitive_count += g.primitive_count;
    }
    return in;
}

BuildInputs make_tlas_inputs(Device& device, Commands& commands,
                             const std::vector<scene::Instance>& instances,
                             const std::vector<VkDeviceAddress>& blas_addresses, uint32_t build_flags,
                             bool instance_pointers, uint32_t primitive_offset, bool zeroed_host_instances) {
    BuildInputs in;
    in.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
    in.flags = vk_build_flags(build_flags);
    in.instance_pointers = instance_pointers;
    in.instance_offset = primitive_offset;
    // primitiveOffset applies to the array the build reads: the records, or the pointers to them.
    const uint32_t record_offset = instance_pointers ? 0 : primitive_offset;
    auto bytes = instance_bytes(instances, blas_addresses, instance_pointers);
    bytes.insert(bytes.begin(), record_offset, std::byte{0});
    if (zeroed_host_instances) {
        in.buffers.emplace_back(device, std::max<VkDeviceSize>(bytes.size(), 16), input_usage, true);
        if (!in.buffers.back().mapped()) throw std::runtime_error("no host-visible, coherent memory for instances");
        std::memset(in.buffers.back().mapped(), 0, in.buffers.back().size());
    } else {
        in.buffers.push_back(make_buffer_with(device, commands, bytes, input_usage));
    }
    VkAccelerationStructureGeometryKHR vg{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    vg.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
    vg.geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
    vg.geometry.instances.arrayOfPointers = instance_pointers ? VK_TRUE : VK_FALSE;
    vg.geometry.instances.data.deviceAddress = in.buffers.back().address();
    if (instance_pointers) {
        // Each pointer names a 16-byte aligned VkAccelerationStructureInstanceKHR
        // (the specification's valid usage of arrayOfPointers); the records are 64 bytes from
        // a buffer start, so every one is.
        const VkDeviceAddress base = in.buffers.back().address();
        std::vector<VkDeviceAddress> pointers(primitive_offset / sizeof(VkDeviceAddress) + instances.size());
        for (size_t i = 0; i < instances.size(); ++i)
            pointers[primitive_offset / sizeof(VkDeviceAddress) + i] =
                base + (instances.size() - 1 - i) * sizeof(VkAccelerationStructureInstanceKHR);
        const auto* first = reinterpret_cast<const std::byte*>(pointers.data());
        in.buffers.push_back(make_buffer_with(device, commands, {first, pointers.size() * sizeof(VkDeviceAddress)},
                                              input_usage));
        vg.geometry.instances.data.deviceAddress = in.buffers.back().address();
    }
    in.geometries.push_back(vg);
    in.ranges.push_back({static_cast<uint32_t>(instances.size()), primitive_offset, 0, 0});
    in.primitive_count = instances.size();
    return in;
}

void update_tlas_instances(Device& device, Commands& commands, BuildInputs& inputs,
                           const std::vector<scene::Instance>& instances,
                           const std::vector<VkDeviceAddress>& blas_addresses) {
    auto bytes = instance_bytes(instances, blas_addresses, inputs.instance_pointers);
    if (instances.size() != inputs.ranges.at(0).primitiveCount)
        throw std::logic_error("a TLAS frame must keep the instance count");
    upload(device, commands, inputs.buffers.at(0), bytes, inputs.instance_pointers ? 0 : inputs.instance_offset);
}

void set_geometries(VkAccelerationStructureBuildGeometryInfoKHR& info, const BuildInputs& inputs,
                    std::vector<const VkAccelerationStructureGeometryKHR*>& pointers) {
    info.geometryCount = static_cast<uint32_t>(inputs.geometries.size());
    info.pGeometries = nullptr;
    info.ppGeometries = nullptr;
    if (!inputs.geometry_pointers) {
        info.pGeometries = inputs.geometries.data();
        return;
    }
    // pointers[i] names geometry i; pGeometries stays NULL (only one of the two may be non-NULL).
    pointers.clear();
    for (const auto& g : inputs.geometries) pointers.push_back(&g);
    info.ppGeometries = pointers.data();
}

BuildSizes query_build_sizes(Device& device, const BuildInputs& inputs) {
    VkAccelerationStructureBuildGeometryInfoKHR info{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    info.type = inputs.type;
    info.flags = inputs.flags;
    info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
    std::vector<const VkAccelerationStructureGeometryKHR*> pointers;
    set_geometries(info, inputs, pointers);
    std::vector<uint32_t> max_counts;
    for (const auto& r : inputs.ranges) max_counts.push_back(r.primitiveCount);
    VkAccelerationStructureBuildSizesInfoKHR sizes{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
    device.fn().vkGetAccelerationStructureBuildSizesKHR(
        device.handle(), VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &info, max_counts.data(), &sizes);
    return {sizes.accelerationStructureSize, sizes.buildScratchSize, sizes.updateScratchSize};
}

VkDeviceAddress Scratch::reserve(VkDeviceSize size) {
    VkDeviceSize alignment = std::max<VkDeviceSize>(device_.caps().min_scratch_offset_alignment, 1);
    peak_ = std::max(peak_, size);
    VkDeviceSize needed = std::max<VkDeviceSize>(size, 256) + alignment;
    if (!buffer_ || buffer_.size() < needed)
        buffer_ = Buffer(device_, needed,
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    return align_up(buffer_.address(), alignment);
}

void cmd_build_barrier(Device& device, VkCommandBuffer cmd) {
    barrier(device, cmd,
            VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR | VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR | VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR |
                VK_ACCESS_TRANSFER_WRITE_BIT,
            VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR | VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR | VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR |
                VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

void cmd_trace_barrier(Device& device, VkCommandBuffer cmd) {
    barrier(device, cmd,
            VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR | VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR | VK_ACCESS_TRANSFER_WRITE_BIT,
            VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
            VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR | VK_ACCESS_SHADER_READ_BIT |
                VK_ACCESS_SHADER_WRITE_BIT);
}

}  // namespace asb::vk
