// AABBs in the reference's leaves (primitives.hpp): the ray against the primitive's box and the
// dispatch to its procedural shape, inline as they run for every AABB a walk reaches; the shapes'
// reports are aabb_box.cpp's and aabb_sphere.cpp's. Internal to asb_reference.
#pragma once

#include <algorithm>
#include <optional>
#include <utility>

#include "reference/constants.hpp"
#include "reference/geometry.hpp"
#include "reference/primitives.hpp"

namespace asb::reference {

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

// The box shape's report (aabb_box.cpp) and the sphere shape's (aabb_sphere.cpp), as
// reference.hpp describes them.
void box_report(const PrimitiveRay& r, const AabbTouch& touch, const double* box, Candidate& c);
std::optional<Candidate> sphere_reports(const PrimitiveRay& r, double t_pos, const double* box, Candidate& c);

// The slab test of the box [lo - pad, hi + pad] (pad may be negative: a shrunk box).
inline Slab slab(const RayFrame& f, const double* lo, const double* hi, double pad) {
    Slab s;
    for (int a = 0; a < 3; ++a) {
        const double l = lo[a] - pad, h = hi[a] + pad;
        if (l > h) return s;
        if (f.d[a] == 0) {
            if (f.o[a] < l || f.o[a] > h) return s;
            continue;
        }
        double t0 = (l - f.o[a]) * f.inv_d[a], t1 = (h - f.o[a]) * f.inv_d[a];
        if (t0 > t1) std::swap(t0, t1);
        s.near_t[a] = t0;
        s.t_enter = std::max(s.t_enter, t0);
        s.t_exit = std::min(s.t_exit, t1);
    }
    s.hit = s.t_enter <= s.t_exit;
    return s;
}

// Tests the AABB `box` (lo, hi as 6 consecutive doubles): false when even the box grown by T_pos
// misses [tmin, tmax].
inline bool touch_aabb(const PrimitiveRay& r, const double* box, AabbTouch& out) {
    const RayFrame& f = *r.f;
    const double tmin = r.tmin, tmax0 = r.tmax0;
    const double S = std::max({r.o_abs, max_abs3(box), max_abs3(box + 3)});
    const double t_pos = r.k_eps_kappa * S + r.t_xform;
    out.t_pos = t_pos;
    const Slab& enlarged = out.enlarged = slab(f, box, box + 3, t_pos);
    if (!enlarged.hit || std::max(enlarged.t_enter, tmin) > std::min(enlarged.t_exit, tmax0)) return false;
    const Slab& exact = out.exact = slab(f, box, box + 3, 0);
    const Slab& shrunk = out.shrunk = slab(f, box, box + 3, -t_pos);
    out.exact_touch = exact.hit && std::max(exact.t_enter, tmin) <= std::min(exact.t_exit, tmax0);
    out.robust = shrunk.hit && std::max(shrunk.t_enter, tmin) < std::min(shrunk.t_exit, tmax0);
    return true;
}

// Writes an AABB's own fields of `c`: whether and where the intersection shader MUST run
// (box_touch, box_entry) and, when the hit group has an intersection shader, what the shape
// reports. Returns a second report: a sphere's other root, when either root may be reported.
inline std::optional<Candidate> aabb_candidate(const PrimitiveRay& r, const AabbTouch& touch,
                                               const double* box, model::AabbShape shape,
                                               bool intersection_shader, Candidate& c) {
    c.box_touch = touch.robust ? 1 : 2;
    c.box_entry = std::max(touch.exact_touch ? touch.exact.t_enter : touch.enlarged.t_enter, r.tmin);
    c.t_tol = std::max(touch.t_pos / r.f->d_len, r.tol->t_abs);  // until a shape report refines it
    c.exists = 0;
    if (!intersection_shader) {
        c.dropped = DropReason::no_intersection_shader;
        return std::nullopt;
    }
    if (shape == model::AabbShape::reports) return std::nullopt;  // candidates.cpp adds its reports
    if (shape == model::AabbShape::box) {
        box_report(r, touch, box, c);
        return std::nullopt;
    }
    return sphere_reports(r, touch.t_pos, box, c);
}

}  // namespace asb::reference
