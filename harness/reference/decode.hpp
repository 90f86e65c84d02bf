// Decoding of the device input bytes (R7.3). Internal to
// asb_reference but exposed so the tests can check decoding directly.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "reference/box.hpp"
#include "scene/scene.hpp"

namespace asb::reference {

float half_to_float(uint16_t h);
float snorm16_to_float(int16_t c);  // max(c / 32767, -1)

// One geometry of a BLAS state after decode, in BLAS (object) space, in double.
struct DecodedGeometry {
    bool is_aabb = false;
    uint32_t flags = 0;
    model::AabbShape shape = model::AabbShape::box;
    // AabbShape::reports: per primitive, or one list for every primitive (scene::AabbGeometry).
    std::vector<std::vector<model::ProceduralReport>> reports;
    // triangles: 9 doubles per primitive (V0, V1, V2 after the geometry transform);
    // AABBs: 6 doubles per primitive (lo, hi).
    std::vector<double> data;
    std::vector<uint8_t> active;      // NaN x (R3) -> 0
    std::vector<uint8_t> degenerate;  // zero area (R2.6) -> 1 (triangles)
    uint32_t primitive_count = 0;
    // Of the active, non-degenerate primitives: each one's box (the min and max of its vertices or
    // corners, rounded outward; other primitives' boxes are undefined), and over all of them the
    // largest |coordinate| and the bounds (max_abs 0 and empty bounds when there are none).
    std::vector<BoxF> boxes;
    double max_abs = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
};

std::vector<DecodedGeometry> decode_blas(const scene::BlasState& state);
// The same, written over `out`, whose storage is reused (a rebuild of the same scene allocates
// nothing).
void decode_blas(const scene::BlasState& state, std::vector<DecodedGeometry>& out);

// The unnormalised geometric normal cross(V1 - V0, V2 - V0) of a triangle given as 9 doubles
// (V0, V1, V2): zero for a degenerate one (R2.6).
void triangle_normal(const double* v, double n[3]);

// Reads the vertex of index `vertex_index` as the device does (formats of R7.2, stride).
void decode_vertex(const scene::TriangleGeometry& g, uint64_t vertex_index, float out[3]);
void decode_vertex_at(const scene::TriangleGeometry& g, uint64_t byte_offset, float out[3]);
// decode_vertex_at for the optional vertex formats (R7.2).
void decode_optional_vertex_at(const scene::TriangleGeometry& g, uint64_t byte_offset, float out[3]);

}  // namespace asb::reference
