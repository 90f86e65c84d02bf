#include "reference/decode.hpp"
#include "reference/memory.hpp"
#include "reference/parallel.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace asb::reference {

// IEEE 754 binary16: a sign bit, 5 exponent bits (bias 15; 0: subnormal, 31: inf or NaN) and 10
// mantissa bits, so a subnormal is mantissa 2^-24 and a normal (1024 + mantissa) 2^(exponent - 25).
float half_to_float(uint16_t h) {
    const uint32_t sign = (h >> 15) & 1u;
    const uint32_t exponent = (h >> 10) & 0x1Fu;
    const uint32_t mantissa = h & 0x3FFu;
    float magnitude;
    if (exponent == 0) {
        magnitude = std::ldexp(static_cast<float>(mantissa), -24);
    } else if (exponent == 31) {
        magnitude = mantissa == 0 ? INFINITY : NAN;
    } else {
        magnitude = std::ldexp(static_cast<float>(mantissa | 0x400u), static_cast<int>(exponent) - 25);
    }
    return sign ? -magnitude : magnitude;
}

float snorm16_to_float(int16_t c) {
    return std::max(static_cast<float>(c) / 32767.0f, -1.0f);
}

namespace {

// The spec's "Conversion From Normalized Fixed-Point to Floating-Point" for b-bit components:
// UNORM c / (2^b - 1), SNORM max(c / (2^(b-1) - 1), -1).
float unorm_to_float(uint32_t c, int bits) {
    return static_cast<float>(c) / static_cast<float>((1u << bits) - 1u);
}
float snorm_to_float(int32_t c, int bits) {
    return std::max(static_cast<float>(c) / static_cast<float>((1 << (bits - 1)) - 1), -1.0f);
}

}  // namespace

namespace {

template <typename T>
T load(const std::vector<std::byte>& bytes, uint64_t offset) {
    if (offset + sizeof(T) > bytes.size()) throw std::out_of_range("reference: read past the input bytes");
    T value;
    std::memcpy(&value, bytes.data() + offset, sizeof(T));
    return value;
}

// The bounds of a range of primitives, combined over ranges in any order (minima and maxima are
// exact).
struct Bounds {
    double max_abs = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    void add(const Bounds& o) {
        max_abs = std::max(max_abs, o.max_abs);
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], o.lo[a]), hi[a] = std::max(hi[a], o.hi[a]);
    }
};

// The box of a primitive of `points` points (3 doubles each), added to `bounds`.
BoxF bound_primitive(const double* v, int points, Bounds& bounds) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int p = 0; p < points; ++p)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], v[3 * p + a]);
            hi[a] = std::max(hi[a], v[3 * p + a]);
            bounds.max_abs = std::max(bounds.max_abs, std::abs(v[3 * p + a]));
        }
    for (int a = 0; a < 3; ++a)
        bounds.lo[a] = std::min(bounds.lo[a], lo[a]), bounds.hi[a] = std::max(bounds.hi[a], hi[a]);
    return outward_box(lo, hi);
}

void set_bounds(DecodedGeometry& out, const std::vector<Bounds>& ranges) {
    Bounds all;
    for (const Bounds& b : ranges) all.add(b);
    out.max_abs = all.max_abs;
    for (int a = 0; a < 3; ++a) out.lo[a] = all.lo[a], out.hi[a] = all.hi[a];
}

}  // namespace

void decode_vertex(const scene::TriangleGeometry& g, uint64_t vertex_index, float out[3]) {
    decode_vertex_at(g, vertex_index * g.vertex_stride, out);
}

void decode_vertex_at(const scene::TriangleGeometry& g, uint64_t base, float out[3]) {
    const auto& b = g.vertex_bytes;
    switch (g.vertex_format) {
        case model::VertexFormat::r32g32b32_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = load<float>(b, base + 4 * i);
            break;
        case model::VertexFormat::r32g32_sfloat:
            for (int i = 0; i < 2; ++i) out[i] = load<float>(b, base + 4 * i);
            out[2] = 0.0f;
            break;
        case model::VertexFormat::r16g16b16a16_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = half_to_float(load<uint16_t>(b, base + 2 * i));
            break;
        case model::VertexFormat::r16g16_sfloat:
            for (int i = 0; i < 2; ++i) out[i] = half_to_float(load<uint16_t>(b, base + 2 * i));
            out[2] = 0.0f;
            break;
        case model::VertexFormat::r16g16b16a16_snorm:
            for (int i = 0; i < 3; ++i) out[i] = snorm16_to_float(load<int16_t>(b, base + 2 * i));
            break;
        case model::VertexFormat::r16g16_snorm:
            for (int i = 0; i < 2; ++i) out[i] = snorm16_to_float(load<int16_t>(b, base + 2 * i));
            out[2] = 0.0f;
            break;
        default:
            decode_optional_vertex_at(g, base, out);
    }
}

// The optional vertex formats (R7.2): the 4th component (or A2) is not part of the position.
void decode_optional_vertex_at(const scene::TriangleGeometry& g, uint64_t base, float out[3]) {
    const auto& b = g.vertex_bytes;
    out[2] = 0.0f;
    switch (g.vertex_format) {
        case model::VertexFormat::r32g32b32a32_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = load<float>(b, base + 4 * i);
            break;
        case model::VertexFormat::r16g16b16_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = half_to_float(load<uint16_t>(b, base + 2 * i));
            break;
        case model::VertexFormat::r16g16b16a16_unorm:
            for (int i = 0; i < 3; ++i) out[i] = unorm_to_float(load<uint16_t>(b, base + 2 * i), 16);
            break;
        case model::VertexFormat::r16g16_unorm:
            for (int i = 0; i < 2; ++i) out[i] = unorm_to_float(load<uint16_t>(b, base + 2 * i), 16);
            break;
        case model::VertexFormat::r8g8b8a8_unorm:
            for (int i = 0; i < 3; ++i) out[i] = unorm_to_float(load<uint8_t>(b, base + i), 8);
            break;
        case model::VertexFormat::r8g8b8a8_snorm:
            for (int i = 0; i < 3; ++i) out[i] = snorm_to_float(load<int8_t>(b, base + i), 8);
            break;
        case model::VertexFormat::r8g8_unorm:
            for (int i = 0; i < 2; ++i) out[i] = unorm_to_float(load<uint8_t>(b, base + i), 8);
            break;
        case model::VertexFormat::r8g8_snorm:
            for (int i = 0; i < 2; ++i) out[i] = snorm_to_float(load<int8_t>(b, base + i), 8);
            break;
        case model::VertexFormat::a2b10g10r10_unorm_pack32: {  // R in bits 0..9, G 10..19, B 20..29
            const auto word = load<uint32_t>(b, base);
            for (int i = 0; i < 3; ++i) out[i] = unorm_to_float((word >> (10 * i)) & 1023u, 10);
            break;
        }
        default:
            throw std::invalid_argument("reference: unknown vertex format");
    }
}

namespace {

// Both decoders write over `out`, reusing its storage.
void decode_triangles(const scene::Geometry& geo, DecodedGeometry& out) {
    const auto& g = geo.triangles;
    out.is_aabb = false;
    out.shape = model::AabbShape::box;
    out.flags = geo.flags;
    out.primitive_count = geo.primitive_count;
    reserve_huge(out.data, size_t{geo.primitive_count} * 9);
    out.data.resize(size_t{geo.primitive_count} * 9);
    out.active.resize(geo.primitive_count);  // both written for every primitive below
    out.degenerate.resize(geo.primitive_count);
    reserve_huge(out.boxes, geo.primitive_count);
    out.boxes.resize(geo.primitive_count);
    std::vector<Bounds> range_bounds(default_thread_count());
    bool has_transform = !g.transform_bytes.empty();
    std::array<double, 12> m{};
    if (has_transform) {
        for (int i = 0; i < 12; ++i) m[i] = load<float>(g.transform_bytes, geo.transform_offset + 4ull * i);
    }
    const uint32_t index_size = g.index_type == model::IndexType::uint16 ? 2 : 4;
    const bool xyz_float = g.vertex_format == model::VertexFormat::r32g32b32_sfloat;
    // Primitives are independent: each range of them writes only its own outputs.
    parallel_ranges(geo.primitive_count, grain_heavy, [&](unsigned range, size_t first, size_t last) {
        Bounds bounds;
        for (auto j = static_cast<uint32_t>(first); j < last; ++j) {
            double* v = &out.data[size_t{j} * 9];
            bool nan_x = false;
            for (int k = 0; k < 3; ++k) {
                uint64_t byte;
                if (g.index_type == model::IndexType::none) {
                    // primitiveOffset + stride * firstVertex, then 3j + k vertices on.
                    byte =
                        geo.primitive_offset + uint64_t{g.vertex_stride} * (geo.first_vertex + 3ull * j + k);
                } else {
                    const uint64_t at = geo.primitive_offset + uint64_t{index_size} * (3ull * j + k);
                    const uint64_t index = index_size == 2 ? load<uint16_t>(g.index_bytes, at)
                                                           : load<uint32_t>(g.index_bytes, at);
                    byte = (index + geo.first_vertex) * g.vertex_stride;
                }
                float p[3];
                if (xyz_float) {  // the common format without the general decoder's dispatch
                    if (byte + 12 > g.vertex_bytes.size())
                        throw std::out_of_range("reference: read past the input bytes");
                    std::memcpy(p, g.vertex_bytes.data() + byte, 12);
                } else {
                    decode_vertex_at(g, byte, p);
                }
                if (std::isnan(p[0])) nan_x = true;
                for (int c = 0; c < 3; ++c) v[3 * k + c] = p[c];
            }
            out.active[j] = nan_x ? 0 : 1;
            out.degenerate[j] = 0;
            if (nan_x) continue;
            if (has_transform) {
                for (int k = 0; k < 3; ++k) {
                    const double x = v[3 * k], y = v[3 * k + 1], z = v[3 * k + 2];
                    for (int r = 0; r < 3; ++r)
                        v[3 * k + r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
                }
            }
            double n[3];
            triangle_normal(v, n);
            if (n[0] == 0 && n[1] == 0 && n[2] == 0)
                out.degenerate[j] = 1;
            else
                out.boxes[j] = bound_primitive(v, 3, bounds);
        }
        range_bounds[range] = bounds;
    });
    set_bounds(out, range_bounds);
}

void decode_aabbs(const scene::Geometry& geo, DecodedGeometry& out) {
    out.is_aabb = true;
    out.flags = geo.flags;
    out.shape = geo.aabbs.shape;
    out.reports = geo.aabbs.reports;
    out.primitive_count = geo.primitive_count;
    out.data.resize(size_t{geo.primitive_count} * 6);
    out.active.assign(geo.primitive_count, 1);
    out.degenerate.assign(geo.primitive_count, 0);
    out.boxes.resize(geo.primitive_count);
    std::vector<Bounds> bounds(1);
    for (uint32_t j = 0; j < geo.primitive_count; ++j) {
        const uint64_t base = geo.primitive_offset + uint64_t{geo.aabbs.stride} * j;
        for (int c = 0; c < 6; ++c)
            out.data[size_t{j} * 6 + c] = load<float>(geo.aabbs.aabb_bytes, base + 4ull * c);
        if (std::isnan(out.data[size_t{j} * 6]))
            out.active[j] = 0;
        else
            out.boxes[j] = bound_primitive(&out.data[size_t{j} * 6], 2, bounds[0]);
    }
    set_bounds(out, bounds);
}

}  // namespace

void triangle_normal(const double* v, double n[3]) {
    const double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]};
    const double e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

void decode_blas(const scene::BlasState& state, std::vector<DecodedGeometry>& out) {
    out.resize(state.geometries.size());
    for (size_t i = 0; i < state.geometries.size(); ++i) {
        const scene::Geometry& g = state.geometries[i];
        if (g.is_triangles)
            decode_triangles(g, out[i]);
        else
            decode_aabbs(g, out[i]);
    }
}

std::vector<DecodedGeometry> decode_blas(const scene::BlasState& state) {
    std::vector<DecodedGeometry> out;
    decode_blas(state, out);
    return out;
}

}  // namespace asb::reference
