#include "reference/positions.hpp"

#include <cmath>
#include <cstring>

#include "reference/decode.hpp"

namespace asb::reference {

namespace {

// One rounding of a single-precision operation (round to nearest): u = 2^-24.
constexpr double unit_roundoff = 0x1p-24;
// A sum of n products in any order (each product and each addition rounded once) is within
// gamma_n * sum |terms| of the exact value, gamma_n = n u / (1 - n u) (Higham, "Accuracy and
// Stability of Numerical Algorithms", 3.1); m0 x + m1 y + m2 z + m3 is such a sum with n = 4.
constexpr double gamma4 = 4 * unit_roundoff / (1 - 4 * unit_roundoff);
// Denormal intermediates may be flushed to zero (Vulkan "Floating-Point Computation"): each of
// the 7 operations may lose up to the smallest normal.
constexpr double flush_floor = 7 * 0x1p-126;

bool float_format(model::VertexFormat f) {
    return f == model::VertexFormat::r32g32b32_sfloat || f == model::VertexFormat::r32g32_sfloat ||
           f == model::VertexFormat::r16g16b16a16_sfloat || f == model::VertexFormat::r16g16_sfloat;
}

}  // namespace

const ExpectedPositions::Geometry* ExpectedPositions::find(int32_t blas, uint32_t geometry) const {
    if (blas < 0 || static_cast<size_t>(blas) >= blases.size()) return nullptr;
    const auto& geometries = blases[static_cast<size_t>(blas)];
    return geometry < geometries.size() ? &geometries[geometry] : nullptr;
}

double transformed_tolerance(const float m[4], const double p[3]) {
    const double sum = std::abs(double{m[0]} * p[0]) + std::abs(double{m[1]} * p[1]) +
                       std::abs(double{m[2]} * p[2]) + std::abs(double{m[3]});
    return gamma4 * sum + flush_floor;
}

ExpectedPositions expected_positions(const SceneState& state) {
    ExpectedPositions out;
    out.blases.resize(state.blas_states.size());
    for (size_t bi = 0; bi < state.blas_states.size(); ++bi) {
        const scene::BlasState* blas = state.blas_states[bi];
        if (blas == nullptr) continue;
        const std::vector<DecodedGeometry> decoded = decode_blas(*blas);
        // The same bytes without the geometry transforms: the vertices the transform multiplies.
        scene::BlasState plain = *blas;
        for (auto& g : plain.geometries) g.triangles.transform_bytes.clear();
        const std::vector<DecodedGeometry> untransformed = decode_blas(plain);
        auto& geometries = out.blases[bi];
        geometries.resize(decoded.size());
        for (size_t gi = 0; gi < decoded.size(); ++gi) {
            const scene::Geometry& source = blas->geometries[gi];
            ExpectedPositions::Geometry& g = geometries[gi];
            g.triangles = source.is_triangles;
            if (!g.triangles) {
                out.has_aabbs = true;
                continue;
            }
            g.primitive_count = decoded[gi].primitive_count;
            g.vertices = decoded[gi].data;
            g.active = decoded[gi].active;
            g.tolerance.assign(g.vertices.size(), 0.0);
            const auto& t = source.triangles;
            if (!t.transform_bytes.empty()) {
                float m[12];
                std::memcpy(m, t.transform_bytes.data() + source.transform_offset, sizeof m);
                for (size_t v = 0; v + 3 <= g.vertices.size(); v += 3)
                    for (int r = 0; r < 3; ++r)
                        g.tolerance[v + r] = transformed_tolerance(&m[4 * r], &untransformed[gi].data[v]);
            } else if (!float_format(t.vertex_format)) {
                // A normalized format's conversion (R7.2) may round differently: one ulp.
                for (size_t v = 0; v < g.vertices.size(); ++v)
                    g.tolerance[v] = std::abs(g.vertices[v]) * 2 * unit_roundoff;
            }
        }
    }
    return out;
}

}  // namespace asb::reference
