// The required-limit checks of `asbench devices` (vulkan/required_limits.hpp) against the
// specification's Required Limits table: a device at every minimum passes, and each limit moved
// one step past its bound is reported, alone.
#include <gtest/gtest.h>

#include "vulkan/required_limits.hpp"

namespace {

using asb::vk::check_required_limits;
using asb::vk::RayTracingLimits;

// A device reporting exactly the table's bounds.
RayTracingLimits at_the_bounds() {
    RayTracingLimits l;
    l.max_geometry_count = (1ull << 24) - 1;
    l.max_instance_count = (1ull << 24) - 1;
    l.max_primitive_count = (1ull << 29) - 1;
    l.max_per_stage_descriptor_acceleration_structures = 16;
    l.max_per_stage_descriptor_update_after_bind_acceleration_structures = 500000;
    l.max_descriptor_set_acceleration_structures = 16;
    l.max_descriptor_set_update_after_bind_acceleration_structures = 500000;
    l.min_acceleration_structure_scratch_offset_alignment = 256;
    l.shader_group_handle_size = 32;
    l.max_ray_recursion_depth = 1;
    l.max_shader_group_stride = 4096;
    l.shader_group_base_alignment = 64;
    l.shader_group_handle_capture_replay_size = 64;
    l.max_ray_dispatch_invocation_count = 1u << 30;
    l.shader_group_handle_alignment = 32;
    l.max_ray_hit_attribute_size = 32;
    return l;
}

std::vector<std::string> violations(const RayTracingLimits& l) {
    std::vector<std::string> out;
    for (const auto& c : check_required_limits(l))
        if (!c.ok) out.push_back(c.name + " " + c.kind);
    return out;
}

TEST(RequiredLimits, DeviceAtEveryBoundPasses) {
    const auto checks = check_required_limits(at_the_bounds());
    EXPECT_EQ(checks.size(), 19u);
    EXPECT_TRUE(violations(at_the_bounds()).empty());
}

TEST(RequiredLimits, EachMinimumOneBelowIsReported) {
    struct Case {
        uint64_t RayTracingLimits::*wide = nullptr;
        uint32_t RayTracingLimits::*narrow = nullptr;
        std::string name;
    };
    const std::vector<Case> minimums = {
        {&RayTracingLimits::max_geometry_count, nullptr, "maxGeometryCount min"},
        {&RayTracingLimits::max_instance_count, nullptr, "maxInstanceCount min"},
        {&RayTracingLimits::max_primitive_count, nullptr, "maxPrimitiveCount min"},
        {nullptr, &RayTracingLimits::max_ray_recursion_depth, "maxRayRecursionDepth min"},
        {nullptr, &RayTracingLimits::max_shader_group_stride, "maxShaderGroupStride min"},
        {nullptr, &RayTracingLimits::max_ray_dispatch_invocation_count, "maxRayDispatchInvocationCount min"},
        {nullptr, &RayTracingLimits::max_ray_hit_attribute_size, "maxRayHitAttributeSize min"},
        {nullptr, &RayTracingLimits::max_descriptor_set_update_after_bind_acceleration_structures,
         "maxDescriptorSetUpdateAfterBindAccelerationStructures min"},
    };
    for (const auto& m : minimums) {
        auto l = at_the_bounds();
        if (m.wide) l.*m.wide -= 1;
        if (m.narrow) l.*m.narrow -= 1;
        EXPECT_EQ(violations(l), std::vector<std::string>{m.name}) << m.name;
    }
}

TEST(RequiredLimits, MaximumsAndExactValues) {
    auto l = at_the_bounds();
    l.shader_group_base_alignment = 128;
    EXPECT_EQ(violations(l), std::vector<std::string>{"shaderGroupBaseAlignment max"});
    l = at_the_bounds();
    l.shader_group_handle_alignment = 64;
    EXPECT_EQ(violations(l), std::vector<std::string>{"shaderGroupHandleAlignment max"});
    l = at_the_bounds();
    l.shader_group_handle_capture_replay_size = 65;
    EXPECT_EQ(violations(l), std::vector<std::string>{"shaderGroupHandleCaptureReplaySize max"});
    l = at_the_bounds();
    l.shader_group_handle_size = 16;  // exact: smaller is as wrong as larger
    EXPECT_EQ(violations(l), std::vector<std::string>{"shaderGroupHandleSize exact"});
    l.shader_group_handle_size = 64;
    EXPECT_EQ(violations(l), std::vector<std::string>{"shaderGroupHandleSize exact"});
    l = at_the_bounds();
    l.min_acceleration_structure_scratch_offset_alignment = 512;
    EXPECT_EQ(violations(l), std::vector<std::string>{"minAccelerationStructureScratchOffsetAlignment max"});
    l.min_acceleration_structure_scratch_offset_alignment = 96;
    EXPECT_EQ(violations(l),
              std::vector<std::string>{"minAccelerationStructureScratchOffsetAlignment power of two"});
    // Smaller alignments and larger counts than the bounds are allowed.
    l = at_the_bounds();
    l.shader_group_base_alignment = 16;
    l.min_acceleration_structure_scratch_offset_alignment = 128;
    l.max_instance_count = 1ull << 32;
    EXPECT_TRUE(violations(l).empty());
}

TEST(RequiredLimits, UpdateAfterBindIsAtLeastThePlainLimit) {
    auto l = at_the_bounds();
    l.max_per_stage_descriptor_acceleration_structures = 600000;
    EXPECT_EQ(violations(l),
              std::vector<std::string>{"maxPerStageDescriptorUpdateAfterBindAccelerationStructures at "
                                       "least maxPerStageDescriptorAccelerationStructures"});
}

}  // namespace
