// Acceleration structures: creation, device inputs from the scene, size queries, the scratch
// pool and the barriers between structure operations (the operations themselves: as_builder.hpp).
// Knows the scene's bytes, nothing of JSON.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "scene/scene.hpp"
#include "vulkan/resources.hpp"

namespace asb::vk {

class AccelerationStructure {
  public:
    AccelerationStructure() = default;
    AccelerationStructure(Device& device, VkAccelerationStructureTypeKHR type, VkDeviceSize size);
    // At `offset` (a multiple of 256) of a buffer shared with other structures.
    AccelerationStructure(Device& device, VkAccelerationStructureTypeKHR type, VkDeviceSize size,
                          std::shared_ptr<Buffer> shared, VkDeviceSize offset);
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
    void create(Device& device, VkBuffer buffer, VkDeviceSize offset);

    Device* device_ = nullptr;
    Buffer buffer_;
    std::shared_ptr<Buffer> shared_;  // the shared buffer it lies in, or empty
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
    bool geometry_pointers = false;  // pass the geometries through ppGeometries, not pGeometries
    // TLAS: buffers[0] holds the instances in reverse order and buffers[1] the pointers to them
    // (arrayOfPointers), so a driver that ignores the pointers reads them in the wrong order.
    bool instance_pointers = false;
    uint32_t instance_offset = 0;  // TLAS: bytes before the instances (or pointers) in their buffer
};

// Points `info` at the geometries of `inputs`, through pGeometries or ppGeometries (the pointers
// kept in `pointers`, which must outlive the use of `info`).
void set_geometries(VkAccelerationStructureBuildGeometryInfoKHR& info, const BuildInputs& inputs,
                    std::vector<const VkAccelerationStructureGeometryKHR*>& pointers);

// BLAS inputs from one state of a scene BLAS (the first build or an update step).
BuildInputs make_blas_inputs(Device& device, Commands& commands, const scene::BlasState& state,
                             uint32_t build_flags);
// TLAS inputs from instances; blas_addresses[i] is the address of scene BLAS i. With
// `zeroed_host_instances` the records lie in mapped host-visible memory and are zeros (every
// instance inactive) until update_tlas_instances writes them.
BuildInputs make_tlas_inputs(Device& device, Commands& commands,
                             const std::vector<scene::Instance>& instances,
                             const std::vector<VkDeviceAddress>& blas_addresses, uint32_t build_flags,
                             bool instance_pointers = false, uint32_t primitive_offset = 0,
                             bool zeroed_host_instances = false);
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
