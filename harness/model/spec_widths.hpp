// The bit widths the Vulkan specification gives the fields a case sets, as masks of their low
// bits. One definition for the loader's ranges, the scene's defaults, the device seam, the
// reference and the comparator. No Vulkan: the values are the spec's, checked against nothing
// here (vulkan/model_values.cpp checks the flag values against the Vulkan headers).
#pragma once

#include <cstdint>

namespace asb::model {

// A mask of the low `bits` bits (bits < 32).
constexpr uint32_t low_bits(int bits) {
    return (uint32_t{1} << bits) - 1;
}

// VkAccelerationStructureInstanceKHR (Vulkan spec, "Acceleration Structures", the instance
// bit-fields): instanceCustomIndex:24 (gl_InstanceCustomIndexEXT holds its low 24 bits, the upper 8
// zero; docs/oracle.md R6.1), mask:8, instanceShaderBindingTableRecordOffset:24 and flags:8.
inline constexpr uint32_t instance_custom_index_mask = low_bits(24);
inline constexpr uint32_t instance_mask_mask = low_bits(8);
inline constexpr uint32_t instance_sbt_offset_mask = low_bits(24);
inline constexpr uint32_t instance_flags_mask = low_bits(8);
// traceRayEXT's arguments (Vulkan spec, "Ray Tracing", "Shader Binding Table" > "Hit Shaders" and
// "Miss Shaders"; GLSL_EXT_ray_tracing; SPIR-V OpTraceRayKHR; docs/oracle.md R5.6): only the 8
// least-significant bits of cullMask, the 4 of sbtRecordOffset and sbtRecordStride and the 16 of
// missIndex are used.
inline constexpr uint32_t cull_mask_mask = low_bits(8);
inline constexpr uint32_t sbt_record_offset_mask = low_bits(4);
inline constexpr uint32_t sbt_record_stride_mask = low_bits(4);
inline constexpr uint32_t miss_index_mask = low_bits(16);

}  // namespace asb::model
