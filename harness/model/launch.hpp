// How a ray batch is launched: which trace command, and the launch size. Part of the case model
// (no Vulkan, no JSON); the names follow the case format's "launch" object (cases/README.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace asb::model {

enum class LaunchCommand : uint32_t {
    trace_rays = 0,  // vkCmdTraceRaysKHR
    indirect = 1,    // vkCmdTraceRaysIndirectKHR (rayTracingPipelineTraceRaysIndirect)
    indirect2 = 2,   // vkCmdTraceRaysIndirect2KHR (maintenance1's rayTracingPipelineTraceRaysIndirect2)
};

struct Launch {
    LaunchCommand command = LaunchCommand::trace_rays;
    // width, height, depth; without it the batch's own layout (its rays in a row, or the
    // generator's width x height), depth 1. A size with a zero is a zero-sized launch: nothing
    // runs, nothing is written. Otherwise the product is the batch's ray count, ray index
    // x + y * width + z * width * height.
    std::optional<std::array<uint32_t, 3>> size;
    // The acceleration-structure descriptor traced: the case's TLAS, or a null descriptor
    // (VK_EXT_robustness2's nullDescriptor), against which every ray must miss.
    bool null_acceleration_structure = false;

    bool operator==(const Launch&) const = default;
};

}  // namespace asb::model
