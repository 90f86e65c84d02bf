// The expected fetched positions (VK_KHR_ray_tracing_position_fetch, docs/oracle.md R9): the
// object-space vertices of every triangle as the device reads its bytes, after the geometry
// transform, with the tolerance the specification allows. No Vulkan, no JSON.
#pragma once

#include <cstdint>
#include <vector>

#include "reference/reference.hpp"

namespace asb::reference {

struct ExpectedPositions {
    struct Geometry {
        bool triangles = false;
        uint32_t primitive_count = 0;
        // 9 per primitive: V0, V1, V2 (x, y, z), decoded (R7.2) and transformed in double.
        std::vector<double> vertices;
        // 9 per primitive: 0 (the exact float) without a geometry transform and with a float
        // vertex format; else the bound of R9.1.
        std::vector<double> tolerance;
        std::vector<uint8_t> active;  // NaN x (R3): never hit, so never fetched
    };
    // By scene BLAS index, the traced state's geometries (empty for an empty BLAS).
    std::vector<std::vector<Geometry>> blases;
    bool has_aabbs = false;  // some traced BLAS has AABB geometry (any-hits not on triangles)

    // The geometry, or nullptr when `blas` or `geometry` is out of range.
    const Geometry* find(int32_t blas, uint32_t geometry) const;
};

// The fp32 error bound of one transformed coordinate m0*x + m1*y + m2*z + m3, computed at
// standard floating-point precision in any order (R9.1).
double transformed_tolerance(const float m[4], const double p[3]);

ExpectedPositions expected_positions(const SceneState& state);

}  // namespace asb::reference
