// The reference's intersection of each kind of primitive with one ray in one instance (object
// space), in double: triangles (triangle.cpp), and AABBs (aabb.cpp) with their procedural shapes,
// boxes (aabb_box.cpp) and spheres (aabb_sphere.cpp). Each kind first runs the tests that drop a
// primitive (no candidate is made for it), then writes its own fields of the candidate; the
// fields common to both kinds are candidates.cpp's. Internal to asb_reference.
#pragma once

#include <cstdint>
#include <optional>

#include "reference/constants.hpp"
#include "reference/geometry.hpp"
#include "reference/reference.hpp"

namespace asb::reference {

// What the primitive tests read of one ray in one instance.
struct PrimitiveRay {
    const RayFrame* f;  // the object-space ray
    const ResolvedTolerances* tol;
    double k_eps_kappa;  // K_pos ε κ: T_pos = k_eps_kappa S (section T)
    double o_abs;        // |o|∞ (object space)
    double pad;          // no T_pos inside the BLAS exceeds it
    double tmin, tmax0;  // the ray's interval as given (t_far shrinks apart from it)
};

// ---- Triangles (triangle.cpp) --------------------------------------------------------------

// A triangle's intersection and its tolerances (section T).
struct TriangleTest {
    TriangleHit h;
    double t_pos = 0, t_tol = 0;  // T_pos and T_t
    double md = 0;                // the least signed distance to an edge (negative: outside)
    bool grazing = false;         // |cos θ| <= T_face: hit, miss, facing and culling are MAY
};
// Intersects the triangle `v` (V0, V1, V2 as 9 consecutive doubles) and runs the tests that drop
// it: false when the ray passes outside its edge band or outside [tmin, tmax] by more than T_t.
bool test_triangle(const PrimitiveRay& r, const double* v, TriangleTest& out);

// The facing rules of one instance and ray: FLIP_FACING (R2.2) and the ray's face culling (R5.3),
// which the instance's FACING_CULL_DISABLE turns off.
struct Facing {
    bool flip, cull_back, cull_front;
};
Facing facing_rules(uint32_t ray_flags, uint32_t instance_flags);

// Writes a triangle's own fields of `c` (t, certainty, barycentrics, hit kinds, face culling);
// returns what the watertight grouping needs of it (its edge_info, watertight.hpp).
uint8_t triangle_candidate(const PrimitiveRay& r, const TriangleTest& t, const Facing& facing, Candidate& c);

// ---- AABBs (aabb.cpp) ----------------------------------------------------------------------

// The ray against an axis-aligned box (the slab test): where it enters and leaves the box, and
// where it crosses each axis's near side.
struct Slab {
    bool hit = false;
    double t_enter = -inf, t_exit = inf;
    double near_t[3] = {-inf, -inf, -inf};
};

// The closed box of an AABB against [tmin, tmax]: the box as given and grown and shrunk by T_pos.
struct AabbTouch {
    double t_pos = 0;
    Slab enlarged, exact, shrunk;
    bool exact_touch = false;  // the exact box meets [tmin, tmax]
    bool robust = false;       // so does the shrunk box, with room to spare
};
// Tests the AABB `box` (lo, hi as 6 consecutive doubles): false when even the box grown by T_pos
// misses [tmin, tmax].
bool touch_aabb(const PrimitiveRay& r, const double* box, AabbTouch& out);

// Writes an AABB's own fields of `c`: whether and where the intersection shader MUST run
// (box_touch, box_entry) and, when the hit group has an intersection shader, what the shape
// reports. Returns a second report: a sphere's other root, when either root may be reported.
std::optional<Candidate> aabb_candidate(const PrimitiveRay& r, const AabbTouch& touch, const double* box,
                                        model::AabbShape shape, bool intersection_shader, Candidate& c);

// The box shape's report (aabb_box.cpp) and the sphere shape's (aabb_sphere.cpp), as
// reference.hpp describes them.
void box_report(const PrimitiveRay& r, const AabbTouch& touch, const double* box, Candidate& c);
std::optional<Candidate> sphere_reports(const PrimitiveRay& r, double t_pos, const double* box, Candidate& c);

}  // namespace asb::reference
