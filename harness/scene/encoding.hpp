// Vertex formats, index types and range offsets: how a mesh or a list of boxes becomes the
// bytes the device reads, and how those bytes decode back (the reference may use the decoders).
//
// Encodings: r32* copy fp32 bits; r16*_sfloat round to nearest even binary16 (NaN stays NaN,
// overflow is an error); r16*_snorm store round(clamp(x, -1, 1) * 32767) (NaN stores 0: snorm
// has no NaN, so every triangle is active) and decode as max(c / 32767, -1). Two-component
// formats drop z, which must then be 0. The fourth component of r16g16b16a16 is 0.
//
// Layout (offsets as VkAccelerationStructureBuildRangeInfoKHR reads them):
//   indexed:     index_bytes = primitive_offset padding bytes, then 3 * triangles indices;
//                vertex_bytes = first_vertex * stride padding bytes, then the vertices.
//   non-indexed: vertex_bytes = primitive_offset padding bytes, first_vertex * stride padding
//                bytes, then 3 * triangles de-indexed vertices.
//   transform:   transform_bytes = transform_offset padding bytes, then the 48-byte matrix.
//   AABBs:       aabb_bytes = primitive_offset padding bytes, then `stride`-apart records.
// Padding (offsets and the tail of every stride) is `padding_byte`: 0x7f7f7f7f is 3.4e38 as
// fp32 and NaN as binary16, never a valid copy of the data; a triangle geometry's case may choose
// another (TriangleEncoding::padding).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/case_model.hpp"
#include "scene/generators.hpp"
#include "scene/scene.hpp"

namespace asb::scene {

inline constexpr std::byte padding_byte{0x7f};

uint32_t vertex_element_size(VertexFormat format);     // bytes of one packed vertex
uint32_t vertex_component_size(VertexFormat format);   // 4, 2 or 1 (4 for a packed 32-bit word)
uint32_t vertex_component_count(VertexFormat format);  // position components stored: 2 or 3
bool vertex_format_is_normalized(VertexFormat format);  // UNORM or SNORM: no NaN, so no inactive vertex
bool vertex_format_is_unsigned(VertexFormat format);    // UNORM: [0, 1]
uint32_t index_size(IndexType type);                   // 2, 4, 0 for none

void encode_position(VertexFormat format, const Vec3& position, std::byte* out);
Vec3 decode_position(VertexFormat format, const std::byte* in);     // z = 0 for two-component formats
Vec3 quantize_position(VertexFormat format, const Vec3& position);  // decode(encode(position))

struct TriangleEncoding {
    VertexFormat format = VertexFormat::r32g32b32_sfloat;
    uint32_t stride = 0;  // 0: packed
    IndexType index_type = IndexType::uint32;
    std::optional<model::Matrix3x4> transform;
    model::RangeInfo range;
    std::byte padding = padding_byte;  // the case's "padding_byte"
};

// `pointer` names the geometry ("/geometries/3"); errors point below it (vertex_format,
// vertex_stride, index_type, range/primitive_offset, ...).
Geometry encode_triangles(const Mesh& mesh, const TriangleEncoding& encoding, const std::string& pointer);

Geometry encode_aabbs(std::span<const model::Aabb> aabbs, uint32_t stride, AabbShape shape,
                      const model::RangeInfo& range, const std::string& pointer);

// The 3 * primitive_count vertex positions the device consumes, in order (offsets, first_vertex
// and indices applied; geometry transform not applied).
std::vector<Vec3> decode_triangle_vertices(const Geometry& geometry);
// The geometry transform, if the geometry has one.
std::optional<model::Matrix3x4> decode_transform(const Geometry& geometry);
// The primitive_count boxes the device consumes.
std::vector<model::Aabb> decode_aabbs(const Geometry& geometry);

}  // namespace asb::scene
