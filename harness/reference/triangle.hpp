// Triangles in the reference's leaves (primitives.hpp): the test that drops a triangle and the
// fields of its candidate, inline as they run for every triangle a walk reaches; the exact
// intersection (finish_intersection) and the public intersect_triangle are triangle.cpp's.
// Internal to asb_reference.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "reference/constants.hpp"
#include "reference/decode.hpp"
#include "reference/geometry.hpp"
#include "reference/primitives.hpp"
#include "reference/watertight.hpp"

namespace asb::reference {

// A triangle's intersection and its tolerances (section T).
struct TriangleTest {
    TriangleHit h;
    double t_pos = 0, t_tol = 0;  // T_pos and T_t
    double md = 0;                // the least signed distance to an edge (negative: outside)
    bool grazing = false;         // |cos θ| <= T_face: hit, miss, facing and culling are MAY
};
// The facing rules of one instance and ray: FLIP_FACING (R2.2) and the ray's face culling (R5.3),
// which the instance's FACING_CULL_DISABLE turns off.
struct Facing {
    bool flip, cull_back, cull_front;
};

// The triangle's vertices relative to the ray origin, projected onto the ray-space basis (p), and
// the 2D edge functions w (w[i] belongs to the edge opposite V_i).
struct ProjectedTriangle {
    const double* v;  // V0, V1, V2
    double p[3][2];
    double w[3];
    double sum;  // w[0] + w[1] + w[2]: twice the signed projected area
};

inline ProjectedTriangle project_triangle(const RayFrame& f, const double* v) {
    ProjectedTriangle q;
    q.v = v;
    for (int i = 0; i < 3; ++i) {
        const double r[3] = {v[3 * i] - f.o[0], v[3 * i + 1] - f.o[1], v[3 * i + 2] - f.o[2]};
        q.p[i][0] = dot3(r, f.e1);
        q.p[i][1] = dot3(r, f.e2);
    }
    auto cross2 = [](const double* a, const double* b) { return a[0] * b[1] - a[1] * b[0]; };
    q.w[0] = cross2(q.p[1], q.p[2]);
    q.w[1] = cross2(q.p[2], q.p[0]);
    q.w[2] = cross2(q.p[0], q.p[1]);
    q.sum = q.w[0] + q.w[1] + q.w[2];
    return q;
}

// Cheap conservative rejection: the ray passes farther than `pad` (times grazing_edge_band_scale
// when grazing) outside an edge.
inline bool triangle_rejected(const RayFrame& f, const ProjectedTriangle& q, const double n[3], double pad,
                              double face) {
    if (q.sum == 0) return false;
    const double nd = dot3(n, f.d);
    const bool grazing = nd * nd <= face * face * dot3(n, n) * f.d_len2;
    const double band = grazing ? pad * grazing_edge_band_scale : pad;
    for (int i = 0; i < 3; ++i) {
        const double s = q.sum > 0 ? q.w[i] : -q.w[i];
        if (s >= 0) continue;
        const double* a = q.p[(i + 1) % 3];
        const double* b = q.p[(i + 2) % 3];
        const double l2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]);
        if (s * s > band * band * l2) return true;
    }
    return false;
}

// The intersection of a projected triangle whose unnormalised normal is `n` (triangle.cpp).
TriangleHit finish_intersection(const RayFrame& f, const ProjectedTriangle& q, const double n[3]);

// Intersects the triangle `v` (V0, V1, V2 as 9 consecutive doubles) and runs the tests that drop
// it: false when the ray passes outside its edge band or outside [tmin, tmax] by more than T_t.
inline bool test_triangle(const PrimitiveRay& r, const double* v, TriangleTest& out) {
    const RayFrame& f = *r.f;
    const ResolvedTolerances& tol = *r.tol;
    const ProjectedTriangle projected = project_triangle(f, v);
    double normal[3];
    triangle_normal(v, normal);
    if (triangle_rejected(f, projected, normal, r.pad, tol.face)) return false;
    TriangleHit& h = out.h;
    h = finish_intersection(f, projected, normal);
    if (!h.plane_hit) return false;
    const double S =
        std::max({r.o_abs, max_abs3(v), max_abs3(v + 3), max_abs3(v + 6), std::abs(h.t) * max_abs3(f.d)});
    const double t_pos = r.k_eps_kappa * S + r.t_xform;
    const bool grazing = std::abs(h.cos_theta) <= tol.face;
    double t_tol =
        t_pos / (f.d_len * std::max(std::abs(h.cos_theta), t_cos_floor)) + t_relative * std::abs(h.t);
    t_tol = std::max(t_tol, tol.t_abs);
    const double md = std::min({h.edge_distance[0], h.edge_distance[1], h.edge_distance[2]});
    out.t_pos = t_pos, out.t_tol = t_tol, out.md = md, out.grazing = grazing;
    if (md < -t_pos && !grazing) return false;
    if (grazing && md < -t_pos * grazing_edge_band_scale) return false;
    if (h.t < r.tmin - t_tol || h.t > r.tmax0 + t_tol) return false;
    return true;
}

inline Facing facing_rules(uint32_t ray_flags, uint32_t instance_flags) {
    const bool cull_disable = instance_flags & model::instance_flag::triangle_facing_cull_disable;
    Facing facing;
    facing.flip = instance_flags & model::instance_flag::triangle_flip_facing;
    facing.cull_back = !cull_disable && (ray_flags & model::ray_flag::cull_back_facing_triangles);
    facing.cull_front = !cull_disable && (ray_flags & model::ray_flag::cull_front_facing_triangles);
    return facing;
}

// Writes a triangle's own fields of `c` (t, certainty, barycentrics, hit kinds, face culling);
// returns what the watertight grouping needs of it (its edge_info, watertight.hpp).
inline uint8_t triangle_candidate(const PrimitiveRay& r, const TriangleTest& t, const Facing& facing,
                                  Candidate& c) {
    const TriangleHit& h = t.h;
    const double t_pos = t.t_pos, t_tol = t.t_tol, tmin = r.tmin, tmax0 = r.tmax0;
    c.t = h.t;
    c.t_tol = t_tol;
    c.certain = t.md > t_pos && h.t > tmin + t_tol && h.t < tmax0 - t_tol && !t.grazing;
    // What watertight() needs of an ambiguous triangle within T_pos of an edge.
    uint8_t near_info = 0;
    if (!c.certain && !t.grazing && h.t > tmin + t_tol && h.t < tmax0 - t_tol) {
        uint8_t near_edges = 0;
        for (int e = 0; e < 3; ++e)
            if (std::abs(h.edge_distance[e]) <= t_pos) near_edges |= static_cast<uint8_t>(1u << e);
        if (near_edges != 0)
            near_info = near_edges | (h.n_dot_d < 0 ? edge_info_facing_negative : 0) | edge_info_near;
    }
    c.attr[0] = h.u;
    c.attr[1] = h.v;
    c.attr_tol = std::max(r.tol->bary_abs, t_pos / h.min_altitude);
    const bool front = (h.n_dot_d < 0) != facing.flip;
    c.hit_kind_mask = t.grazing ? (hit_kind_bit(hit_kind_front_facing) | hit_kind_bit(hit_kind_back_facing))
                                : hit_kind_bit(front ? hit_kind_front_facing : hit_kind_back_facing);
    // R5.3: a grazing triangle's facing is ambiguous, and so is its culling.
    if ((facing.cull_back || facing.cull_front) && t.grazing) {
        c.dropped = DropReason::face_culled;
        c.drop_certain = 0;
    } else if ((facing.cull_back && !front) || (facing.cull_front && front)) {
        c.dropped = DropReason::face_culled;
    }
    return near_info;
}

}  // namespace asb::reference
