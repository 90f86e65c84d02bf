// The case model spells Vulkan's enum and flag values without the Vulkan headers
// (model/case_model.hpp, model/spec_widths.hpp); this seam casts them to the Vulkan types
// (acceleration.cpp, pipeline.cpp). Here each one is checked against the headers at compile time.
#include <cstdint>

#include "model/case_model.hpp"
#include "model/spec_widths.hpp"
#include "vulkan/vk.hpp"

namespace asb::vk {
namespace {

namespace m = model;

// VkGeometryFlagBitsKHR
static_assert(m::geometry_flag::opaque == VK_GEOMETRY_OPAQUE_BIT_KHR);
static_assert(m::geometry_flag::no_duplicate_any_hit == VK_GEOMETRY_NO_DUPLICATE_ANY_HIT_INVOCATION_BIT_KHR);

// VkBuildAccelerationStructureFlagBitsKHR
static_assert(m::build_flag::allow_update == VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_UPDATE_BIT_KHR);
static_assert(m::build_flag::allow_compaction == VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_COMPACTION_BIT_KHR);
static_assert(m::build_flag::prefer_fast_trace == VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR);
static_assert(m::build_flag::prefer_fast_build == VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_BUILD_BIT_KHR);
static_assert(m::build_flag::low_memory == VK_BUILD_ACCELERATION_STRUCTURE_LOW_MEMORY_BIT_KHR);
// VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_DATA_ACCESS_KHR (VK_KHR_ray_tracing_position_fetch) is
// newer than Debian 12's headers (1.3.239): checked where they have it.
#ifdef VK_KHR_ray_tracing_position_fetch
static_assert(m::build_flag::allow_data_access == VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_DATA_ACCESS_KHR);
#endif

// VkGeometryInstanceFlagBitsKHR
static_assert(m::instance_flag::triangle_facing_cull_disable ==
              VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR);
static_assert(m::instance_flag::triangle_flip_facing == VK_GEOMETRY_INSTANCE_TRIANGLE_FLIP_FACING_BIT_KHR);
static_assert(m::instance_flag::force_opaque == VK_GEOMETRY_INSTANCE_FORCE_OPAQUE_BIT_KHR);
static_assert(m::instance_flag::force_no_opaque == VK_GEOMETRY_INSTANCE_FORCE_NO_OPAQUE_BIT_KHR);

// VkPipelineCreateFlagBits
static_assert(m::pipeline_flag::skip_triangles == VK_PIPELINE_CREATE_RAY_TRACING_SKIP_TRIANGLES_BIT_KHR);
static_assert(m::pipeline_flag::skip_aabbs == VK_PIPELINE_CREATE_RAY_TRACING_SKIP_AABBS_BIT_KHR);

// VkFormat and VkIndexType
static_assert(static_cast<uint32_t>(m::VertexFormat::r32g32b32_sfloat) == VK_FORMAT_R32G32B32_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r32g32_sfloat) == VK_FORMAT_R32G32_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16b16a16_sfloat) == VK_FORMAT_R16G16B16A16_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16b16a16_snorm) == VK_FORMAT_R16G16B16A16_SNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16_sfloat) == VK_FORMAT_R16G16_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16_snorm) == VK_FORMAT_R16G16_SNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r32g32b32a32_sfloat) == VK_FORMAT_R32G32B32A32_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16b16_sfloat) == VK_FORMAT_R16G16B16_SFLOAT);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16b16a16_unorm) == VK_FORMAT_R16G16B16A16_UNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r16g16_unorm) == VK_FORMAT_R16G16_UNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r8g8b8a8_unorm) == VK_FORMAT_R8G8B8A8_UNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r8g8b8a8_snorm) == VK_FORMAT_R8G8B8A8_SNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r8g8_unorm) == VK_FORMAT_R8G8_UNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::r8g8_snorm) == VK_FORMAT_R8G8_SNORM);
static_assert(static_cast<uint32_t>(m::VertexFormat::a2b10g10r10_unorm_pack32) == VK_FORMAT_A2B10G10R10_UNORM_PACK32);
static_assert(static_cast<uint32_t>(m::IndexType::uint16) == VK_INDEX_TYPE_UINT16);
static_assert(static_cast<uint32_t>(m::IndexType::uint32) == VK_INDEX_TYPE_UINT32);
static_assert(static_cast<uint32_t>(m::IndexType::none) == VK_INDEX_TYPE_NONE_KHR);

// The widths of VkAccelerationStructureInstanceKHR's bit-fields: all ones stored in each field
// reads back as the model's mask.
constexpr VkAccelerationStructureInstanceKHR all_ones_instance(uint32_t ones = ~0u) {
    VkAccelerationStructureInstanceKHR i{};
    i.instanceCustomIndex = ones;
    i.mask = ones;
    i.instanceShaderBindingTableRecordOffset = ones;
    i.flags = ones;
    return i;
}
static_assert(all_ones_instance().instanceCustomIndex == m::instance_custom_index_mask);
static_assert(all_ones_instance().mask == m::instance_mask_mask);
static_assert(all_ones_instance().instanceShaderBindingTableRecordOffset == m::instance_sbt_offset_mask);
static_assert(all_ones_instance().flags == m::instance_flags_mask);

}  // namespace
}  // namespace asb::vk
