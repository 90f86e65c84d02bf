#include "vulkan/required_limits.hpp"

namespace asb::vk {

std::vector<LimitCheck> check_required_limits(const RayTracingLimits& l) {
    std::vector<LimitCheck> out;
    auto row = [&](const char* name, const char* kind, uint64_t required, uint64_t reported) {
        const std::string k = kind;
        const bool ok = k == "exact" ? reported == required
                        : k == "max" ? reported <= required
                                     : reported >= required;
        out.push_back({name, k, required, reported, ok});
    };
    constexpr uint64_t two_24 = uint64_t{1} << 24, two_29 = uint64_t{1} << 29, two_30 = uint64_t{1} << 30;
    // VK_KHR_ray_tracing_pipeline and VK_KHR_acceleration_structure rows, in the table's order.
    row("shaderGroupHandleSize", "exact", 32, l.shader_group_handle_size);
    row("maxRayRecursionDepth", "min", 1, l.max_ray_recursion_depth);
    row("maxShaderGroupStride", "min", 4096, l.max_shader_group_stride);
    row("shaderGroupBaseAlignment", "max", 64, l.shader_group_base_alignment);
    row("maxGeometryCount", "min", two_24 - 1, l.max_geometry_count);
    row("maxInstanceCount", "min", two_24 - 1, l.max_instance_count);
    row("maxPrimitiveCount", "min", two_29 - 1, l.max_primitive_count);
    row("maxPerStageDescriptorAccelerationStructures", "min", 16,
        l.max_per_stage_descriptor_acceleration_structures);
    row("maxPerStageDescriptorUpdateAfterBindAccelerationStructures", "min", 500000,
        l.max_per_stage_descriptor_update_after_bind_acceleration_structures);
    row("maxDescriptorSetAccelerationStructures", "min", 16, l.max_descriptor_set_acceleration_structures);
    row("maxDescriptorSetUpdateAfterBindAccelerationStructures", "min", 500000,
        l.max_descriptor_set_update_after_bind_acceleration_structures);
    row("minAccelerationStructureScratchOffsetAlignment", "max", 256,
        l.min_acceleration_structure_scratch_offset_alignment);
    row("shaderGroupHandleCaptureReplaySize", "max", 64, l.shader_group_handle_capture_replay_size);
    row("maxRayDispatchInvocationCount", "min", two_30, l.max_ray_dispatch_invocation_count);
    row("shaderGroupHandleAlignment", "max", 32, l.shader_group_handle_alignment);
    row("maxRayHitAttributeSize", "min", 32, l.max_ray_hit_attribute_size);
    // Footnote 9: each update-after-bind limit is at least the corresponding plain one.
    auto at_least = [&](const char* name, const char* other, uint64_t reported, uint64_t other_value) {
        out.push_back(
            {name, std::string("at least ") + other, other_value, reported, reported >= other_value});
    };
    at_least("maxPerStageDescriptorUpdateAfterBindAccelerationStructures",
             "maxPerStageDescriptorAccelerationStructures",
             l.max_per_stage_descriptor_update_after_bind_acceleration_structures,
             l.max_per_stage_descriptor_acceleration_structures);
    at_least("maxDescriptorSetUpdateAfterBindAccelerationStructures",
             "maxDescriptorSetAccelerationStructures",
             l.max_descriptor_set_update_after_bind_acceleration_structures,
             l.max_descriptor_set_acceleration_structures);
    // VkPhysicalDeviceAccelerationStructurePropertiesKHR: the scratch alignment "must be a power
    // of two".
    const uint64_t scratch = l.min_acceleration_structure_scratch_offset_alignment;
    out.push_back({"minAccelerationStructureScratchOffsetAlignment", "power of two", 0, scratch,
                   scratch != 0 && (scratch & (scratch - 1)) == 0});
    return out;
}

}  // namespace asb::vk
