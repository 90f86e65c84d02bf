// Vertex formats, strides, index types, offsets and padding: the bytes the device reads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "scene/encoding.hpp"
#include "scene/numeric.hpp"
#include "scene/scene.hpp"
#include "scene_test_support.hpp"

namespace asb::scene {
namespace {

using testing::call;
using testing::single_blas_case;
using testing::triangle_geometry;
using testing::triangles_of;

const Geometry& only_geometry(const Scene& scene) {
    return scene.blases.at(0).built.geometries.at(0);
}

std::string error_pointer(const model::Case& c) {
    try {
        build_scene(c, ".");
    } catch (const SceneError& error) {
        return error.pointer;
    }
    return "<no error>";
}

template <typename T>
T load(const std::vector<std::byte>& bytes, size_t offset) {
    T value;
    std::memcpy(&value, bytes.data() + offset, sizeof value);
    return value;
}

bool all_padding(const std::vector<std::byte>& bytes, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
        if (bytes[i] != padding_byte) return false;
    return true;
}

// The triangles the device reads equal the mesh's triangles, for every layout choice.
void expect_same_triangles(const Geometry& geometry, const Mesh& mesh, VertexFormat format) {
    const auto vertices = decode_triangle_vertices(geometry);
    ASSERT_EQ(vertices.size(), 3 * size_t(geometry.primitive_count));
    for (size_t k = 0; k < vertices.size(); ++k) {
        const Vec3 expected = quantize_position(format, mesh.positions[mesh.indices[k]]);
        EXPECT_EQ(vertices[k], expected) << k;
    }
}

TEST(Formats, EachFormatDecodesBack) {
    const Vec3 p{0.25f, -0.75f, 0.5f};
    std::byte bytes[12];
    encode_position(VertexFormat::r32g32b32_sfloat, p, bytes);
    EXPECT_EQ(decode_position(VertexFormat::r32g32b32_sfloat, bytes), p);
    encode_position(VertexFormat::r32g32_sfloat, {p[0], p[1], 0}, bytes);
    EXPECT_EQ(decode_position(VertexFormat::r32g32_sfloat, bytes), (Vec3{p[0], p[1], 0}));
    // Values exact in binary16 survive; others round to the nearest binary16.
    for (const VertexFormat half : {VertexFormat::r16g16b16a16_sfloat, VertexFormat::r16g16_sfloat}) {
        const bool three = vertex_component_count(half) == 3;
        encode_position(half, p, bytes);
        const Vec3 decoded = decode_position(half, bytes);
        EXPECT_EQ(decoded[0], p[0]);
        EXPECT_EQ(decoded[1], p[1]);
        EXPECT_EQ(decoded[2], three ? p[2] : 0.0f);
        EXPECT_EQ(load<uint16_t>(std::vector<std::byte>(bytes, bytes + 8), 0), float_to_half(0.25f));
        const float third = 1.0f / 3.0f;
        const float back = quantize_position(half, {third, 0, 0})[0];
        EXPECT_LE(std::fabs(back - third), 0x1.0p-13f);  // half an ulp of binary16 at 1/3
    }
    EXPECT_EQ(vertex_element_size(VertexFormat::r16g16b16a16_sfloat), 8u);
    // snorm: round(clamp(x, -1, 1) * 32767), decoded as max(c / 32767, -1).
    for (const VertexFormat snorm : {VertexFormat::r16g16b16a16_snorm, VertexFormat::r16g16_snorm}) {
        std::byte raw[8];
        encode_position(snorm, {0.5f, -3.0f, 2.0f}, raw);
        int16_t c[2];
        std::memcpy(c, raw, 4);
        EXPECT_EQ(c[0], int16_t(std::lround(0.5 * 32767)));
        EXPECT_EQ(c[1], -32767);
        const Vec3 decoded = decode_position(snorm, raw);
        EXPECT_EQ(decoded[0], float(c[0]) / 32767.0f);
        EXPECT_EQ(decoded[1], -1.0f);
        if (vertex_component_count(snorm) == 3) {
            EXPECT_EQ(decoded[2], 1.0f);
        }
        encode_position(snorm, {NAN, 0, 0}, raw);
        EXPECT_EQ(decode_position(snorm, raw)[0], 0.0f);  // snorm has no NaN
    }
}

TEST(Formats, TwoComponentFormatsNeedFlatData) {
    model::Case flat = single_blas_case({triangle_geometry("g", call("grid"))});
    triangles_of(flat.geometries[0]).vertex_format = VertexFormat::r32g32_sfloat;
    const Scene scene = build_scene(flat, ".");
    EXPECT_EQ(only_geometry(scene).triangles.vertex_stride, 8u);
    model::Case raised = single_blas_case({triangle_geometry("g", call("grid", {{"z", 1}}))});
    triangles_of(raised.geometries[0]).vertex_format = VertexFormat::r16g16_snorm;
    EXPECT_EQ(error_pointer(raised), "/geometries/0/vertex_format");
    model::Case too_large = single_blas_case({triangle_geometry("g", call("grid", {{"size", 1e6}}))});
    triangles_of(too_large.geometries[0]).vertex_format = VertexFormat::r16g16b16a16_sfloat;
    EXPECT_EQ(error_pointer(too_large), "/geometries/0/vertex_format");
}

TEST(Formats, OptionalFormatsUseTheSpecsConversions) {
    std::byte raw[16];
    auto bytes = [&](size_t n) { return std::vector<std::byte>(raw, raw + n); };
    // UNORM8: round(x * 255), decoded as c / 255; the unused 4th component is 0.
    encode_position(VertexFormat::r8g8b8a8_unorm, {0.5f, 1.0f, 0.0f}, raw);
    EXPECT_EQ(bytes(4), (std::vector<std::byte>{std::byte{128}, std::byte{255}, std::byte{0}, std::byte{0}}));
    EXPECT_EQ(decode_position(VertexFormat::r8g8b8a8_unorm, raw), (Vec3{128.0f / 255.0f, 1.0f, 0.0f}));
    // SNORM8: round(clamp(x) * 127), decoded as max(c / 127, -1).
    encode_position(VertexFormat::r8g8_snorm, {-1.0f, 0.5f, 0.0f}, raw);
    EXPECT_EQ(bytes(2), (std::vector<std::byte>{std::byte{0x81}, std::byte{64}}));
    EXPECT_EQ(decode_position(VertexFormat::r8g8_snorm, raw), (Vec3{-1.0f, 64.0f / 127.0f, 0.0f}));
    // UNORM16.
    encode_position(VertexFormat::r16g16_unorm, {0.25f, 0.75f, 0.0f}, raw);
    EXPECT_EQ(load<uint16_t>(bytes(4), 0), 16384u);
    EXPECT_EQ(decode_position(VertexFormat::r16g16_unorm, raw)[1], 49151.0f / 65535.0f);
    // A2B10G10R10: R in bits 0..9, B in 20..29, A2 zero.
    encode_position(VertexFormat::a2b10g10r10_unorm_pack32, {1.0f, 0.0f, 0.5f}, raw);
    EXPECT_EQ(load<uint32_t>(bytes(4), 0), 1023u | (512u << 20));
    EXPECT_EQ(decode_position(VertexFormat::a2b10g10r10_unorm_pack32, raw), (Vec3{1.0f, 0.0f, 512.0f / 1023.0f}));
    // Floats: three halves in 6 bytes, four singles in 16 (w = 0).
    const Vec3 p{0.25f, -0.75f, 0.5f};
    encode_position(VertexFormat::r16g16b16_sfloat, p, raw);
    EXPECT_EQ(decode_position(VertexFormat::r16g16b16_sfloat, raw), p);
    encode_position(VertexFormat::r32g32b32a32_sfloat, p, raw);
    EXPECT_EQ(decode_position(VertexFormat::r32g32b32a32_sfloat, raw), p);
    EXPECT_EQ(load<float>(bytes(16), 12), 0.0f);
    // Element and component sizes (a packed word counts as one 4-byte component).
    EXPECT_EQ(vertex_element_size(VertexFormat::r16g16b16_sfloat), 6u);
    EXPECT_EQ(vertex_element_size(VertexFormat::r32g32b32a32_sfloat), 16u);
    EXPECT_EQ(vertex_element_size(VertexFormat::r8g8_snorm), 2u);
    EXPECT_EQ(vertex_component_size(VertexFormat::r8g8b8a8_unorm), 1u);
    EXPECT_EQ(vertex_component_size(VertexFormat::a2b10g10r10_unorm_pack32), 4u);
    EXPECT_EQ(vertex_component_count(VertexFormat::r16g16_unorm), 2u);
    EXPECT_TRUE(vertex_format_is_normalized(VertexFormat::r8g8_snorm));
    EXPECT_FALSE(vertex_format_is_unsigned(VertexFormat::r8g8_snorm));
    EXPECT_FALSE(vertex_format_is_normalized(VertexFormat::r16g16b16_sfloat));
}

TEST(Formats, UnormFormatsNeedPositionsInTheUnitCube) {
    model::Case negative = single_blas_case({triangle_geometry("g", call("grid"))});  // centred on 0
    triangles_of(negative.geometries[0]).vertex_format = VertexFormat::r8g8b8a8_unorm;
    EXPECT_EQ(error_pointer(negative), "/geometries/0/vertex_format");
    model::Case inside = single_blas_case({triangle_geometry("g", call("grid", {{"size", 0.5}}))});
    triangles_of(inside.geometries[0]).vertex_format = VertexFormat::r8g8b8a8_snorm;
    EXPECT_EQ(only_geometry(build_scene(inside, ".")).triangles.vertex_stride, 4u);
}

TEST(Layout, EveryFormatIndexTypeAndStrideReadsBackTheMesh) {
    const Mesh mesh = generate_triangles(call("grid", {{"nx", 3}, {"ny", 2}, {"size", 1.5}}), "/g");
    for (const VertexFormat format :
         {VertexFormat::r32g32b32_sfloat, VertexFormat::r32g32_sfloat, VertexFormat::r16g16b16a16_sfloat,
          VertexFormat::r16g16b16a16_snorm, VertexFormat::r16g16_sfloat, VertexFormat::r16g16_snorm}) {
        for (const IndexType index_type : {IndexType::uint16, IndexType::uint32, IndexType::none}) {
            for (const uint32_t extra_stride : {0u, 4u, 12u}) {
                TriangleEncoding encoding;
                encoding.format = format;
                encoding.index_type = index_type;
                encoding.stride = extra_stride == 0 ? 0 : vertex_element_size(format) + extra_stride;
                const Geometry g = encode_triangles(mesh, encoding, "/geometries/0");
                const uint32_t stride = vertex_element_size(format) + extra_stride;
                EXPECT_EQ(g.triangles.vertex_stride, stride);
                expect_same_triangles(g, mesh, format);
                const size_t vertices =
                    index_type == IndexType::none ? mesh.indices.size() : mesh.positions.size();
                EXPECT_EQ(g.triangles.vertex_bytes.size(), vertices * stride);
                EXPECT_EQ(g.triangles.index_bytes.size(), mesh.indices.size() * index_size(index_type));
                for (size_t v = 0; v < vertices && extra_stride > 0; ++v)
                    EXPECT_TRUE(all_padding(g.triangles.vertex_bytes,
                                            v * stride + vertex_element_size(format), (v + 1) * stride));
            }
        }
    }
}

TEST(Layout, IndexBytesAreLittleEndianOfTheRightWidth) {
    const Mesh mesh = generate_triangles(call("closed_fan", {{"valence", 5}}), "/g");
    TriangleEncoding encoding;
    encoding.index_type = IndexType::uint16;
    const Geometry g16 = encode_triangles(mesh, encoding, "/g");
    encoding.index_type = IndexType::uint32;
    const Geometry g32 = encode_triangles(mesh, encoding, "/g");
    for (size_t k = 0; k < mesh.indices.size(); ++k) {
        EXPECT_EQ(load<uint16_t>(g16.triangles.index_bytes, 2 * k), mesh.indices[k]);
        EXPECT_EQ(load<uint32_t>(g32.triangles.index_bytes, 4 * k), mesh.indices[k]);
    }
    model::Case overflow =
        single_blas_case({triangle_geometry("g", call("grid", {{"nx", 300}, {"ny", 300}}))});
    triangles_of(overflow.geometries[0]).index_type = IndexType::uint16;
    EXPECT_EQ(error_pointer(overflow), "/geometries/0/index_type");
}

TEST(Layout, OffsetsLeavePaddingInFront) {
    const Mesh mesh = generate_triangles(call("grid", {{"nx", 2}, {"ny", 2}}), "/g");
    const model::Matrix3x4 transform{1, 0, 0, 5, 0, 1, 0, 6, 0, 0, 1, 7};
    // Indexed: primitive_offset pads the index data, first_vertex the vertex data.
    TriangleEncoding indexed;
    indexed.range.primitive_offset = 12;
    indexed.range.first_vertex = 5;
    indexed.range.transform_offset = 32;
    indexed.transform = transform;
    const Geometry g = encode_triangles(mesh, indexed, "/g");
    EXPECT_EQ(g.primitive_offset, 12u);
    EXPECT_EQ(g.first_vertex, 5u);
    EXPECT_EQ(g.triangles.vertex_count, 5u + mesh.positions.size());
    EXPECT_TRUE(all_padding(g.triangles.index_bytes, 0, 12));
    EXPECT_EQ(load<uint32_t>(g.triangles.index_bytes, 12), mesh.indices[0]);
    EXPECT_TRUE(all_padding(g.triangles.vertex_bytes, 0, 5 * 12));
    EXPECT_EQ(load<float>(g.triangles.vertex_bytes, 5 * 12), mesh.positions[0][0]);
    EXPECT_EQ(g.triangles.transform_bytes.size(), 32u + 48u);
    EXPECT_TRUE(all_padding(g.triangles.transform_bytes, 0, 32));
    EXPECT_EQ(decode_transform(g), transform);
    expect_same_triangles(g, mesh, VertexFormat::r32g32b32_sfloat);
    // A reader that ignored the offsets would see the padding pattern, not a copy of the data.
    EXPECT_FALSE(std::isfinite(load<float>(g.triangles.vertex_bytes, 0)) &&
                 std::fabs(load<float>(g.triangles.vertex_bytes, 0)) < 1e30f);

    // Non-indexed: both offsets pad the vertex data.
    TriangleEncoding flat;
    flat.index_type = IndexType::none;
    flat.range.primitive_offset = 8;
    flat.range.first_vertex = 2;
    const Geometry n = encode_triangles(mesh, flat, "/g");
    EXPECT_TRUE(n.triangles.index_bytes.empty());
    EXPECT_TRUE(all_padding(n.triangles.vertex_bytes, 0, 8 + 2 * 12));
    EXPECT_EQ(n.triangles.vertex_bytes.size(), 8 + 2 * 12 + mesh.indices.size() * 12);
    EXPECT_GE(size_t(n.triangles.vertex_count) * 12, n.triangles.vertex_bytes.size());
    EXPECT_TRUE(n.triangles.transform_bytes.empty());
    expect_same_triangles(n, mesh, VertexFormat::r32g32b32_sfloat);

    // Primitive count defaults to all and may be smaller, never larger.
    EXPECT_EQ(n.primitive_count, mesh.triangle_count());
    TriangleEncoding partial;
    partial.range.primitive_count = 3;
    EXPECT_EQ(encode_triangles(mesh, partial, "/g").primitive_count, 3u);
    model::Case too_many = single_blas_case({triangle_geometry("g", call("grid", {{"nx", 1}, {"ny", 1}}))});
    too_many.geometries[0].range.primitive_count = 3;
    EXPECT_EQ(error_pointer(too_many), "/geometries/0/range/primitive_count");
    model::Case misaligned = single_blas_case({triangle_geometry("g", call("grid"))});
    misaligned.geometries[0].range.primitive_offset = 2;  // uint32 indices
    EXPECT_EQ(error_pointer(misaligned), "/geometries/0/range/primitive_offset");
    model::Case bad_transform = single_blas_case({triangle_geometry("g", call("grid"))});
    triangles_of(bad_transform.geometries[0]).transform = transform;
    bad_transform.geometries[0].range.transform_offset = 8;
    EXPECT_EQ(error_pointer(bad_transform), "/geometries/0/range/transform_offset");
    model::Case bad_stride = single_blas_case({triangle_geometry("g", call("grid"))});
    triangles_of(bad_stride.geometries[0]).vertex_stride = 14;
    EXPECT_EQ(error_pointer(bad_stride), "/geometries/0/vertex_stride");
    triangles_of(bad_stride.geometries[0]).vertex_stride = 8;
    EXPECT_EQ(error_pointer(bad_stride), "/geometries/0/vertex_stride");
}

TEST(Layout, TheCaseChoosesThePaddingByte) {
    // padding_byte fills first_vertex * stride, the range offsets and the stride tails.
    model::Case c = single_blas_case({triangle_geometry("g", call("grid", {{"nx", 1}, {"ny", 1}}))});
    triangles_of(c.geometries[0]).padding_byte = 0x00;
    triangles_of(c.geometries[0]).vertex_stride = 16;
    c.geometries[0].range.first_vertex = 3;
    c.geometries[0].range.primitive_offset = 8;
    const Scene chosen = build_scene(c, ".");
    const Geometry& g = only_geometry(chosen);
    for (size_t i = 0; i < 3 * 16; ++i) EXPECT_EQ(g.triangles.vertex_bytes[i], std::byte{0}) << i;
    for (size_t i = 0; i < 8; ++i) EXPECT_EQ(g.triangles.index_bytes[i], std::byte{0}) << i;
    EXPECT_EQ(g.triangles.vertex_bytes[3 * 16 + 12], std::byte{0}) << "a stride tail";
    // The default is 0x7f, and the choice changes the bytes (and so the content hash).
    triangles_of(c.geometries[0]).padding_byte = 0x7f;
    const Scene default_fill = build_scene(c, ".");
    EXPECT_TRUE(all_padding(only_geometry(default_fill).triangles.vertex_bytes, 0, 3 * 16));
    EXPECT_NE(only_geometry(default_fill).triangles.vertex_bytes, g.triangles.vertex_bytes);
}

TEST(Layout, AabbStrideAndOffset) {
    const auto boxes = generate_aabbs(call("box_grid", {{"nx", 2}, {"ny", 2}}), "/g");
    model::RangeInfo range;
    range.primitive_offset = 16;
    const Geometry g = encode_aabbs(boxes, 40, model::AabbShape::box, range, "/g");
    EXPECT_FALSE(g.is_triangles);
    EXPECT_EQ(g.primitive_count, 4u);
    EXPECT_EQ(g.aabbs.aabb_bytes.size(), 16u + 4 * 40);
    EXPECT_TRUE(all_padding(g.aabbs.aabb_bytes, 0, 16));
    for (size_t n = 0; n < 4; ++n)
        EXPECT_TRUE(all_padding(g.aabbs.aabb_bytes, 16 + n * 40 + 24, 16 + (n + 1) * 40));
    EXPECT_EQ(decode_aabbs(g), boxes);
    EXPECT_THROW(encode_aabbs(boxes, 28, model::AabbShape::box, {}, "/g"), SceneError);
    range.primitive_offset = 4;
    EXPECT_THROW(encode_aabbs(boxes, 24, model::AabbShape::box, range, "/g"), SceneError);
}

TEST(Layout, OrderIsAppliedBeforeEncoding) {
    model::Case sorted = single_blas_case({triangle_geometry("g", call("soup", {{"count", 300}}))});
    model::Case plain = sorted;
    triangles_of(sorted.geometries[0]).order = model::PrimitiveOrder::spatially_sorted;
    triangles_of(sorted.geometries[0]).index_type = IndexType::none;
    triangles_of(plain.geometries[0]).index_type = IndexType::none;
    const auto a = decode_triangle_vertices(only_geometry(build_scene(sorted, ".")));
    const auto b = decode_triangle_vertices(only_geometry(build_scene(plain, ".")));
    auto triangles = [](const std::vector<Vec3>& v) {
        std::multiset<std::array<float, 9>> set;
        for (size_t t = 0; t < v.size() / 3; ++t)
            set.insert({v[3 * t][0], v[3 * t][1], v[3 * t][2], v[3 * t + 1][0], v[3 * t + 1][1],
                        v[3 * t + 1][2], v[3 * t + 2][0], v[3 * t + 2][1], v[3 * t + 2][2]});
        return set;
    };
    EXPECT_NE(a, b);
    EXPECT_EQ(triangles(a), triangles(b));
}

}  // namespace
}  // namespace asb::scene
