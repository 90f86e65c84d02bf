// Acceleration structures: creation, device inputs from the scene, size queries, the scratch
// pool and the barriers between structure operations (the operations themselves: as_builder.hpp).
// Knows the scene's bytes, nothing of JSON.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "scene/scene.hpp"
#include "vulkan/resources.hpp"

namespace asb::vk {

class AccelerationStructure {
  public:
    AccelerationStructure() = default;
    AccelerationStructure(Device& device, VkAccelerationStructureTypeKHR type, VkDeviceSize size);
    ~AccelerationStructure();
    AccelerationStructure(AccelerationStructure&& o) noexcept { *this = std::move(o); }
    AccelerationStructure& operator=(AccelerationStructure&& o) noexcept;
    AccelerationStructure(const AccelerationStructure&) = delete;
    AccelerationStructure& operator=(const AccelerationStructure&) = delete;

    VkAccelerationStructureKHR handle() const { return handle_; }
    VkDeviceAddress address() const { return address_; }
    VkDeviceSize size() const { return size_; }
    VkAccelerationStructureTypeKHR type() const { return type_; }
    explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

  private:
    Device* device_ = nullptr;
    Buffer buffer_;
    VkAccelerationStructureKHR handle_ = VK_NULL_HANDLE;
    VkAccelerationStructureTypeKHR type_ = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
    VkDeviceAddress address_ = 0;
    VkDeviceSize size_ = 0;
};

// The device-side description of a build: geometries pointing at uploaded buffers.
struct BuildInputs {
    VkAccelerationStructureTypeKHR type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
    VkBuildAccelerationStructureFlagsKHR flags = 0;
    std::vector<Buffer> buffers;  // owns the input data
    std::vector<VkAccelerationStructureGeometryKHR> geometries;
    std::vector<VkAccelerationStructureBuildRangeInfoKHR> ranges;
    uint64_t primitive_count = 0;
};

// BLAS inputs from one state of a scene BLAS (the first build or an update step).
BuildInputs make_blas_inputs(Device& device, Commands& commands, const scene::BlasState& state,
                             uint32_t build_flags);
// TLAS inputs from instances; blas_addresses[i] is the address of scene BLAS i.
BuildInputs make_tlas_inputs(Device& device, Commands& commands,
                             const std::vector<scene::Instance>& instances,
                             const std::vector<VkDeviceAddress>& blas_addresses, uint32_t build_flags);
// Replaces the instance data of TLAS inputs in place (for frames).
void update_tlas_instances(Device& device, Commands& commands, BuildInputs& inputs,
                           const std::vector<scene::Instance>& instances,
                           const std::vector<VkDeviceAddress>& blas_addresses);

struct BuildSizes {
    VkDeviceSize acceleration_structure = 0;
    VkDeviceSize build_scratch = 0;
    VkDeviceSize update_scratch = 0;
};
BuildSizes query_build_sizes(Device& device, const BuildInputs& inputs);

// One scratch buffer reused across builds, grown to the largest need; records the peak.
class Scratch {
  public:
    explicit Scratch(Device& device) : device_(device) {}
    // Address of at least `size` bytes aligned to minAccelerationStructureScratchOffsetAlignment.
    VkDeviceAddress reserve(VkDeviceSize size);
    VkDeviceSize peak() const { return peak_; }

  private:
    Device& device_;
    Buffer buffer_;
    VkDeviceSize peak_ = 0;
};

// Barrier: AS writes finished before AS reads/writes by later builds, copies and queries.
void cmd_build_barrier(Device& device, VkCommandBuffer cmd);
// Barrier: AS writes finished before ray-tracing shaders read the structure.
void cmd_trace_barrier(Device& device, VkCommandBuffer cmd);

}  // namespace asb::vk
