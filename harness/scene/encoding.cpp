#include "scene/encoding.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/numeric.hpp"

namespace asb::scene {
namespace {

template <typename T>
void store(std::byte* out, T value) {
    std::memcpy(out, &value, sizeof value);
}
template <typename T>
T load(const std::byte* in) {
    T value;
    std::memcpy(&value, in, sizeof value);
    return value;
}

std::string describe(const Vec3& p) {
    return "(" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) + ")";
}

// Checks that every vertex survives the format: z = 0 for two-component formats, within the
// binary16 range for sfloat16.
void check_representable(VertexFormat format, std::span<const Vec3> positions, const std::string& pointer) {
    const bool two_components = vertex_component_count(format) == 2;
    const bool half = format == VertexFormat::r16g16b16a16_sfloat || format == VertexFormat::r16g16_sfloat ||
                      format == VertexFormat::r16g16b16_sfloat;
    const bool unsigned_normalized = vertex_format_is_unsigned(format);
    if (!two_components && !half && !unsigned_normalized) return;
    for (size_t v = 0; v < positions.size(); ++v) {
        const Vec3& p = positions[v];
        if (two_components && !std::isnan(p[0]) && p[2] != 0.0f)
            throw SceneError{pointer + "/vertex_format",
                             "a two-component vertex format drops z, but vertex " + std::to_string(v) +
                                 " is " + describe(p)};
        if (half)
            for (const float c : p)
                if (std::isfinite(c) && std::fabs(c) > 65504.0f)
                    throw SceneError{
                        pointer + "/vertex_format",
                        "vertex " + std::to_string(v) + " " + describe(p) + " is outside the fp16 range"};
        if (unsigned_normalized && !std::isnan(p[0]))
            for (const float c : p)
                if (!(c >= 0.0f && c <= 1.0f))
                    throw SceneError{pointer + "/vertex_format", "an UNORM vertex format holds [0, 1], but vertex " +
                                                                     std::to_string(v) + " is " + describe(p)};
    }
}

std::vector<std::byte> padding(size_t bytes, std::byte fill = padding_byte) {
    return std::vector<std::byte>(bytes, fill);
}

uint32_t resolve_count(const model::RangeInfo& range, size_t available, const std::string& pointer) {
    if (available > 0xFFFFFFFFull)
        throw SceneError{pointer,
                         "geometry has " + std::to_string(available) + " primitives, more than 2^32-1"};
    const auto count = static_cast<uint32_t>(available);
    if (range.primitive_count && *range.primitive_count > count)
        throw SceneError{pointer + "/range/primitive_count",
                         "primitive_count " + std::to_string(*range.primitive_count) + " exceeds the " +
                             std::to_string(count) + " primitives of the geometry"};
    return range.primitive_count.value_or(count);
}

}  // namespace

namespace {

// How each vertex format stores a position (spec, "Fixed-Point Data Conversions" for the
// normalized ones: UNORM c / (2^b - 1), SNORM max(c / (2^(b-1) - 1), -1)).
enum class Storage { f32, f16, snorm, unorm, packed_unorm10 };
struct FormatLayout {
    Storage storage;
    uint32_t components;  // stored, including an unused 4th (w, or A2)
    uint32_t used;        // position components read: 2 (z = 0) or 3
    uint32_t bits;        // of one component
};

FormatLayout layout_of(VertexFormat format) {
    switch (format) {
        case VertexFormat::r32g32b32_sfloat: return {Storage::f32, 3, 3, 32};
        case VertexFormat::r32g32_sfloat: return {Storage::f32, 2, 2, 32};
        case VertexFormat::r32g32b32a32_sfloat: return {Storage::f32, 4, 3, 32};
        case VertexFormat::r16g16b16a16_sfloat: return {Storage::f16, 4, 3, 16};
        case VertexFormat::r16g16b16_sfloat: return {Storage::f16, 3, 3, 16};
        case VertexFormat::r16g16_sfloat: return {Storage::f16, 2, 2, 16};
        case VertexFormat::r16g16b16a16_snorm: return {Storage::snorm, 4, 3, 16};
        case VertexFormat::r16g16_snorm: return {Storage::snorm, 2, 2, 16};
        case VertexFormat::r16g16b16a16_unorm: return {Storage::unorm, 4, 3, 16};
        case VertexFormat::r16g16_unorm: return {Storage::unorm, 2, 2, 16};
        case VertexFormat::r8g8b8a8_unorm: return {Storage::unorm, 4, 3, 8};
        case VertexFormat::r8g8b8a8_snorm: return {Storage::snorm, 4, 3, 8};
        case VertexFormat::r8g8_unorm: return {Storage::unorm, 2, 2, 8};
        case VertexFormat::r8g8_snorm: return {Storage::snorm, 2, 2, 8};
        case VertexFormat::a2b10g10r10_unorm_pack32: return {Storage::packed_unorm10, 4, 3, 10};
    }
    return {Storage::f32, 0, 0, 0};
}

// One normalized component of `bits` bits at `out` (8 or 16 bits, little-endian).
void store_normalized(std::byte* out, uint32_t bits, bool is_signed, float value) {
    const float max = static_cast<float>((1u << (is_signed ? bits - 1 : bits)) - 1);
    const float lo = is_signed ? -1.0f : 0.0f;
    const long c = std::isnan(value) ? 0 : std::lround(std::clamp(value, lo, 1.0f) * max);
    if (bits == 8)
        store(out, static_cast<uint8_t>(c));
    else
        store(out, static_cast<uint16_t>(c));
}

float load_normalized(const std::byte* in, uint32_t bits, bool is_signed) {
    const float max = static_cast<float>((1u << (is_signed ? bits - 1 : bits)) - 1);
    float c = 0;
    if (bits == 8)
        c = is_signed ? static_cast<float>(load<int8_t>(in)) : static_cast<float>(load<uint8_t>(in));
    else
        c = is_signed ? static_cast<float>(load<int16_t>(in)) : static_cast<float>(load<uint16_t>(in));
    return std::max(c / max, -1.0f);
}

}  // namespace

uint32_t vertex_element_size(VertexFormat format) {
    const FormatLayout l = layout_of(format);
    return l.storage == Storage::packed_unorm10 ? 4 : l.components * l.bits / 8;
}

uint32_t vertex_component_size(VertexFormat format) {
    const FormatLayout l = layout_of(format);
    return l.storage == Storage::packed_unorm10 ? 4 : l.bits / 8;
}

uint32_t vertex_component_count(VertexFormat format) {
    return layout_of(format).used;
}

bool vertex_format_is_normalized(VertexFormat format) {
    const Storage s = layout_of(format).storage;
    return s == Storage::snorm || s == Storage::unorm || s == Storage::packed_unorm10;
}

bool vertex_format_is_unsigned(VertexFormat format) {
    const Storage s = layout_of(format).storage;
    return s == Storage::unorm || s == Storage::packed_unorm10;
}

uint32_t index_size(IndexType type) {
    switch (type) {
        case IndexType::uint16:
            return 2;
        case IndexType::uint32:
            return 4;
        case IndexType::none:
            return 0;
    }
    return 0;
}

void encode_position(VertexFormat format, const Vec3& p, std::byte* out) {
    const FormatLayout l = layout_of(format);
    auto component = [&](uint32_t c) { return c < l.used ? p[c] : 0.0f; };  // an unused w (or A2) is 0
    if (l.storage == Storage::packed_unorm10) {  // R in bits 0..9, G 10..19, B 20..29, A 30..31
        uint32_t word = 0;
        for (uint32_t c = 0; c < 3; ++c) {
            const float v = component(c);
            const auto q = static_cast<uint32_t>(std::isnan(v) ? 0 : std::lround(std::clamp(v, 0.0f, 1.0f) * 1023.0f));
            word |= q << (10 * c);
        }
        store(out, word);
        return;
    }
    for (uint32_t c = 0; c < l.components; ++c) {
        std::byte* at = out + c * l.bits / 8;
        switch (l.storage) {
            case Storage::f32: store(at, component(c)); break;
            case Storage::f16: store(at, float_to_half(component(c))); break;
            case Storage::snorm:
            case Storage::unorm: store_normalized(at, l.bits, l.storage == Storage::snorm, component(c)); break;
            case Storage::packed_unorm10: break;
        }
    }
}

Vec3 decode_position(VertexFormat format, const std::byte* in) {
    const FormatLayout l = layout_of(format);
    Vec3 p{0.0f, 0.0f, 0.0f};
    if (l.storage == Storage::packed_unorm10) {
        const auto word = load<uint32_t>(in);
        for (uint32_t c = 0; c < 3; ++c) p[c] = static_cast<float>((word >> (10 * c)) & 1023u) / 1023.0f;
        return p;
    }
    for (uint32_t c = 0; c < l.used; ++c) {
        const std::byte* at = in + c * l.bits / 8;
        switch (l.storage) {
            case Storage::f32: p[c] = load<float>(at); break;
            case Storage::f16: p[c] = half_to_float(load<uint16_t>(at)); break;
            case Storage::snorm:
            case Storage::unorm: p[c] = load_normalized(at, l.bits, l.storage == Storage::snorm); break;
            case Storage::packed_unorm10: break;
        }
    }
    return p;
}

Vec3 quantize_position(VertexFormat format, const Vec3& position) {
    std::byte element[16];
    encode_position(format, position, element);
    return decode_position(format, element);
}

Geometry encode_triangles(const Mesh& mesh, const TriangleEncoding& encoding, const std::string& pointer) {
    const VertexFormat format = encoding.format;
    const uint32_t element = vertex_element_size(format);
    const uint32_t component = vertex_component_size(format);
    if (element == 0)
        throw SceneError{pointer + "/vertex_format",
                         "unknown vertex format " + std::to_string(static_cast<uint32_t>(format))};
    const uint32_t stride = encoding.stride == 0 ? element : encoding.stride;
    if (stride < element || stride % component != 0)
        throw SceneError{pointer + "/vertex_stride", "vertex_stride " + std::to_string(stride) +
                                                         " must be at least " + std::to_string(element) +
                                                         " and a multiple of " + std::to_string(component)};
    if (mesh.indices.size() % 3 != 0)
        throw SceneError{pointer,
                         "index count " + std::to_string(mesh.indices.size()) + " is not a multiple of 3"};
    for (size_t k = 0; k < mesh.indices.size(); ++k)
        if (mesh.indices[k] >= mesh.positions.size())
            throw SceneError{pointer, "index " + std::to_string(k) + " = " + std::to_string(mesh.indices[k]) +
                                          " addresses no vertex (there are " +
                                          std::to_string(mesh.positions.size()) + ")"};
    check_representable(format, mesh.positions, pointer);
    const model::RangeInfo& range = encoding.range;

    Geometry geometry;
    geometry.is_triangles = true;
    geometry.primitive_count = resolve_count(range, mesh.triangle_count(), pointer);
    geometry.primitive_offset = range.primitive_offset;
    geometry.first_vertex = range.first_vertex;
    geometry.transform_offset = range.transform_offset;
    TriangleGeometry& out = geometry.triangles;
    out.vertex_format = format;
    out.vertex_stride = stride;
    out.index_type = encoding.index_type;

    const bool packed_fp32 = format == VertexFormat::r32g32b32_sfloat && stride == 12;
    auto write_vertices = [&](std::byte* base, auto&& position_of, size_t count) {
        for (size_t v = 0; v < count; ++v) encode_position(format, position_of(v), base + v * stride);
    };

    if (encoding.index_type != IndexType::none) {
        const uint32_t isize = index_size(encoding.index_type);
        if (isize == 0)
            throw SceneError{
                pointer + "/index_type",
                "unknown index type " + std::to_string(static_cast<uint32_t>(encoding.index_type))};
        if (range.primitive_offset % isize != 0)
            throw SceneError{pointer + "/range/primitive_offset",
                             "primitive_offset " + std::to_string(range.primitive_offset) +
                                 " must be a multiple of the index size " + std::to_string(isize)};
        const size_t vertex_count = static_cast<size_t>(range.first_vertex) + mesh.positions.size();
        if (vertex_count > 0xFFFFFFFFull)
            throw SceneError{pointer + "/range/first_vertex", "first_vertex + vertex count exceeds 2^32-1"};
        out.vertex_count = static_cast<uint32_t>(vertex_count);
        const size_t front = static_cast<size_t>(range.first_vertex) * stride;
        if (packed_fp32) {  // padding, then the positions as they are
            out.vertex_bytes.reserve(vertex_count * stride);
            out.vertex_bytes.assign(front, encoding.padding);
            const auto* raw = reinterpret_cast<const std::byte*>(mesh.positions.data());
            out.vertex_bytes.insert(out.vertex_bytes.end(), raw, raw + mesh.positions.size() * 12);
        } else {
            out.vertex_bytes = padding(vertex_count * stride, encoding.padding);
            write_vertices(
                out.vertex_bytes.data() + front, [&](size_t v) -> const Vec3& { return mesh.positions[v]; },
                mesh.positions.size());
        }
        if (encoding.index_type == IndexType::uint32) {
            out.index_bytes.reserve(range.primitive_offset + mesh.indices.size() * 4);
            out.index_bytes.assign(range.primitive_offset, encoding.padding);
            const auto* raw = reinterpret_cast<const std::byte*>(mesh.indices.data());
            out.index_bytes.insert(out.index_bytes.end(), raw, raw + mesh.indices.size() * 4);
        } else {
            out.index_bytes = padding(range.primitive_offset + mesh.indices.size() * isize, encoding.padding);
            std::byte* indices = out.index_bytes.data() + range.primitive_offset;
            for (size_t k = 0; k < mesh.indices.size(); ++k) {
                if (mesh.indices[k] > 0xFFFFu)
                    throw SceneError{pointer + "/index_type",
                                     "index " + std::to_string(mesh.indices[k]) + " does not fit uint16 (" +
                                         std::to_string(mesh.positions.size()) + " vertices); use uint32"};
                store(indices + 2 * k, static_cast<uint16_t>(mesh.indices[k]));
            }
        }
    } else {
        if (range.primitive_offset % component != 0)
            throw SceneError{pointer + "/range/primitive_offset",
                             "primitive_offset " + std::to_string(range.primitive_offset) +
                                 " must be a multiple of the component size " + std::to_string(component)};
        const size_t front = range.primitive_offset + static_cast<size_t>(range.first_vertex) * stride;
        const size_t count = mesh.indices.size();
        // maxVertex covers every byte read from vertexData.
        const size_t vertex_count = (front + stride - 1) / stride + count;
        if (vertex_count > 0xFFFFFFFFull)
            throw SceneError{pointer + "/range/first_vertex", "vertex data exceeds 2^32-1 vertices"};
        out.vertex_count = static_cast<uint32_t>(vertex_count);
        out.vertex_bytes = padding(front + count * stride, encoding.padding);
        write_vertices(
            out.vertex_bytes.data() + front,
            [&](size_t v) -> const Vec3& { return mesh.positions[mesh.indices[v]]; }, count);
    }

    if (encoding.transform) {
        if (range.transform_offset % 16 != 0)
            throw SceneError{
                pointer + "/range/transform_offset",
                "transform_offset " + std::to_string(range.transform_offset) + " must be a multiple of 16"};
        out.transform_bytes = padding(range.transform_offset + 48, encoding.padding);
        std::memcpy(out.transform_bytes.data() + range.transform_offset, encoding.transform->data(), 48);
    }
    return geometry;
}

std::vector<std::vector<model::ProceduralReport>> primitive_reports(const model::AabbGeometry& a,
                                                                    const Geometry& encoded) {
    if (a.shape != AabbShape::reports || a.reports.size() <= 1) return a.reports;
    const size_t first = encoded.primitive_offset / std::max<uint32_t>(a.stride, 1);
    std::vector<std::vector<model::ProceduralReport>> out;
    for (size_t j = 0; j < encoded.primitive_count; ++j)
        out.push_back(first + j < a.reports.size() ? a.reports[first + j] : std::vector<model::ProceduralReport>{});
    return out;
}

Geometry encode_aabbs(std::span<const model::Aabb> aabbs, uint32_t stride, AabbShape shape,
                      const model::RangeInfo& range, const std::string& pointer) {
    if (stride < 24 || stride % 8 != 0)
        throw SceneError{pointer + "/stride", "AABB stride " + std::to_string(stride) +
                                                  " must be at least 24 and a multiple of 8"};
    if (range.primitive_offset % 8 != 0)
        throw SceneError{pointer + "/range/primitive_offset", "primitive_offset " +
                                                                  std::to_string(range.primitive_offset) +
                                                                  " must be a multiple of 8 for AABBs"};
    for (size_t n = 0; n < aabbs.size(); ++n) {
        const auto& m = aabbs[n].min_max;
        if (std::isnan(m[0])) continue;  // inactive
        for (int axis = 0; axis < 3; ++axis)
            if (!(m[axis] <= m[axis + 3]))
                throw SceneError{
                    pointer + "/boxes/" + std::to_string(n),
                    "AABB " + std::to_string(n) + " has min > max (or NaN) on axis " + std::to_string(axis)};
    }
    Geometry geometry;
    geometry.is_triangles = false;
    geometry.primitive_count = resolve_count(range, aabbs.size(), pointer);
    geometry.primitive_offset = range.primitive_offset;
    geometry.first_vertex = range.first_vertex;
    geometry.transform_offset = range.transform_offset;
    AabbGeometry& out = geometry.aabbs;
    out.stride = stride;
    out.shape = shape;
    out.aabb_bytes = padding(range.primitive_offset + aabbs.size() * stride);
    for (size_t n = 0; n < aabbs.size(); ++n)
        std::memcpy(out.aabb_bytes.data() + range.primitive_offset + n * stride, aabbs[n].min_max.data(), 24);
    return geometry;
}

std::vector<Vec3> decode_triangle_vertices(const Geometry& geometry) {
    const TriangleGeometry& t = geometry.triangles;
    std::vector<Vec3> vertices;
    vertices.reserve(3 * static_cast<size_t>(geometry.primitive_count));
    const size_t count = 3 * static_cast<size_t>(geometry.primitive_count);
    if (t.index_type == IndexType::none) {
        const size_t base =
            geometry.primitive_offset + static_cast<size_t>(geometry.first_vertex) * t.vertex_stride;
        for (size_t v = 0; v < count; ++v)
            vertices.push_back(
                decode_position(t.vertex_format, t.vertex_bytes.data() + base + v * t.vertex_stride));
        return vertices;
    }
    const uint32_t isize = index_size(t.index_type);
    for (size_t k = 0; k < count; ++k) {
        const std::byte* at = t.index_bytes.data() + geometry.primitive_offset + k * isize;
        const uint32_t index = isize == 2 ? load<uint16_t>(at) : load<uint32_t>(at);
        const size_t vertex = static_cast<size_t>(index) + geometry.first_vertex;
        vertices.push_back(
            decode_position(t.vertex_format, t.vertex_bytes.data() + vertex * t.vertex_stride));
    }
    return vertices;
}

std::optional<model::Matrix3x4> decode_transform(const Geometry& geometry) {
    const TriangleGeometry& t = geometry.triangles;
    if (!geometry.is_triangles || t.transform_bytes.empty()) return std::nullopt;
    model::Matrix3x4 m;
    std::memcpy(m.data(), t.transform_bytes.data() + geometry.transform_offset, 48);
    return m;
}

std::vector<model::Aabb> decode_aabbs(const Geometry& geometry) {
    std::vector<model::Aabb> boxes(geometry.primitive_count);
    for (size_t n = 0; n < boxes.size(); ++n)
        std::memcpy(boxes[n].min_max.data(),
                    geometry.aabbs.aabb_bytes.data() + geometry.primitive_offset + n * geometry.aabbs.stride,
                    24);
    return boxes;
}

}  // namespace asb::scene
