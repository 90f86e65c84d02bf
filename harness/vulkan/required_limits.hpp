// The specification's required limits for acceleration structures and ray-tracing pipelines
// (the "Required Limits" table of the Limits chapter, quoted in docs/oracle.md), checked
// against what a device reports. Pure logic: no Vulkan calls, so it is tested without a device.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace asb::vk {

// The properties the table constrains, as VkPhysicalDeviceAccelerationStructurePropertiesKHR and
// VkPhysicalDeviceRayTracingPipelinePropertiesKHR report them.
struct RayTracingLimits {
    uint64_t max_geometry_count = 0;
    uint64_t max_instance_count = 0;
    uint64_t max_primitive_count = 0;
    uint32_t max_per_stage_descriptor_acceleration_structures = 0;
    uint32_t max_per_stage_descriptor_update_after_bind_acceleration_structures = 0;
    uint32_t max_descriptor_set_acceleration_structures = 0;
    uint32_t max_descriptor_set_update_after_bind_acceleration_structures = 0;
    uint32_t min_acceleration_structure_scratch_offset_alignment = 0;
    uint32_t shader_group_handle_size = 0;
    uint32_t max_ray_recursion_depth = 0;
    uint32_t max_shader_group_stride = 0;
    uint32_t shader_group_base_alignment = 0;
    uint32_t shader_group_handle_capture_replay_size = 0;
    uint32_t max_ray_dispatch_invocation_count = 0;
    uint32_t shader_group_handle_alignment = 0;
    uint32_t max_ray_hit_attribute_size = 0;
};

// One row of the table, checked: `kind` is "min" (the device must report at least `required`),
// "max" (at most), "exact", "at least <other limit>" (footnote 9: an update-after-bind limit
// is at least its plain counterpart) or "power of two".
struct LimitCheck {
    std::string name;
    std::string kind;
    uint64_t required = 0;
    uint64_t reported = 0;
    bool ok = false;
};

// Every row of the table that applies to a device with VK_KHR_acceleration_structure and
// VK_KHR_ray_tracing_pipeline, in the table's order, followed by the footnote-9 relations and the scratch
// alignment's power of two.
std::vector<LimitCheck> check_required_limits(const RayTracingLimits& limits);

}  // namespace asb::vk
