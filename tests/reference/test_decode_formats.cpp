// The reference's decoder of the optional vertex formats (R7.2): the spec's fixed-point
// conversions (UNORM c / (2^b - 1), SNORM max(c / (2^(b-1) - 1), -1)), half and single floats,
// the packed A2B10G10R10 word with R in its low bits; the 4th component is not part of the position.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "reference/decode.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using testing::append_bytes;

// One vertex of `format` stored as `bytes` (with `stride`), decoded.
template <class T>
std::array<float, 3> decoded(model::VertexFormat format, const std::vector<T>& components, uint32_t stride) {
    scene::TriangleGeometry g;
    g.vertex_format = format;
    g.vertex_stride = stride;
    for (const T& c : components) append_bytes(g.vertex_bytes, c);
    // A second vertex, all ones, so a read past the first one's stride shows.
    while (g.vertex_bytes.size() < 2 * stride) g.vertex_bytes.push_back(std::byte{0xFF});
    std::array<float, 3> out{};
    reference::decode_vertex(g, 0, out.data());
    return out;
}

TEST(DecodeFormats, Unorm) {
    using F = model::VertexFormat;
    EXPECT_EQ(decoded(F::r8g8b8a8_unorm, std::vector<uint8_t>{255, 0, 51, 200}, 4),
              (std::array<float, 3>{1.0f, 0.0f, 51.0f / 255.0f}));
    EXPECT_EQ(decoded(F::r8g8_unorm, std::vector<uint8_t>{128, 255}, 2),
              (std::array<float, 3>{128.0f / 255.0f, 1.0f, 0.0f}));
    EXPECT_EQ(decoded(F::r16g16b16a16_unorm, std::vector<uint16_t>{65535, 16384, 0, 7}, 8),
              (std::array<float, 3>{1.0f, 16384.0f / 65535.0f, 0.0f}));
    EXPECT_EQ(decoded(F::r16g16_unorm, std::vector<uint16_t>{1, 65535}, 4),
              (std::array<float, 3>{1.0f / 65535.0f, 1.0f, 0.0f}));
}

TEST(DecodeFormats, SnormClampsItsMostNegativeValue) {
    using F = model::VertexFormat;
    EXPECT_EQ(decoded(F::r8g8b8a8_snorm, std::vector<int8_t>{-128, -127, 64, 127}, 4),
              (std::array<float, 3>{-1.0f, -1.0f, 64.0f / 127.0f}));
    EXPECT_EQ(decoded(F::r8g8_snorm, std::vector<int8_t>{127, -64}, 2),
              (std::array<float, 3>{1.0f, -64.0f / 127.0f, 0.0f}));
}

TEST(DecodeFormats, FloatsAndThePackedWord) {
    using F = model::VertexFormat;
    EXPECT_EQ(decoded(F::r32g32b32a32_sfloat, std::vector<float>{0.5f, -2.0f, 3.25f, 9.0f}, 16),
              (std::array<float, 3>{0.5f, -2.0f, 3.25f}));
    // binary16 0x3800 = 0.5, 0xC000 = -2, 0x4500 = 5; three halves, 6 bytes.
    EXPECT_EQ(decoded(F::r16g16b16_sfloat, std::vector<uint16_t>{0x3800, 0xC000, 0x4500}, 6),
              (std::array<float, 3>{0.5f, -2.0f, 5.0f}));
    // R = 1023 (bits 0..9), G = 0, B = 512 (bits 20..29), A = 3 (ignored).
    const uint32_t word = 1023u | (0u << 10) | (512u << 20) | (3u << 30);
    EXPECT_EQ(decoded(F::a2b10g10r10_unorm_pack32, std::vector<uint32_t>{word}, 4),
              (std::array<float, 3>{1.0f, 0.0f, 512.0f / 1023.0f}));
}

}  // namespace
}  // namespace asb
