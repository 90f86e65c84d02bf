// AABB primitives: the ray against the primitive's box, and the dispatch to its procedural shape.
#include "reference/primitives.hpp"

#include <algorithm>
#include <utility>

namespace asb::reference {

namespace {

// The slab test of the box [lo - pad, hi + pad] (pad may be negative: a shrunk box).
Slab slab(const RayFrame& f, const double* lo, const double* hi, double pad) {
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

}  // namespace

bool touch_aabb(const PrimitiveRay& r, const double* box, AabbTouch& out) {
    const RayFrame& f = *r.f;
    const double tmin = r.tmin, tmax0 = r.tmax0;
    const double S = std::max({r.o_abs, max_abs3(box), max_abs3(box + 3)});
    const double t_pos = r.k_eps_kappa * S;
    out.t_pos = t_pos;
    const Slab& enlarged = out.enlarged = slab(f, box, box + 3, t_pos);
    if (!enlarged.hit || std::max(enlarged.t_enter, tmin) > std::min(enlarged.t_exit, tmax0)) return false;
    const Slab& exact = out.exact = slab(f, box, box + 3, 0);
    const Slab& shrunk = out.shrunk = slab(f, box, box + 3, -t_pos);
    out.exact_touch = exact.hit && std::max(exact.t_enter, tmin) <= std::min(exact.t_exit, tmax0);
    out.robust = shrunk.hit && std::max(shrunk.t_enter, tmin) < std::min(shrunk.t_exit, tmax0);
    return true;
}

std::optional<Candidate> aabb_candidate(const PrimitiveRay& r, const AabbTouch& touch, const double* box,
                                        model::AabbShape shape, bool intersection_shader, Candidate& c) {
    c.box_touch = touch.robust ? 1 : 2;
    c.box_entry = std::max(touch.exact_touch ? touch.exact.t_enter : touch.enlarged.t_enter, r.tmin);
    c.t_tol = std::max(touch.t_pos / r.f->d_len, r.tol->t_abs);  // until a shape report refines it
    c.exists = 0;
    if (!intersection_shader) {
        c.dropped = DropReason::no_intersection_shader;
        return std::nullopt;
    }
    if (shape == model::AabbShape::box) {
        box_report(r, touch, box, c);
        return std::nullopt;
    }
    return sphere_reports(r, touch.t_pos, box, c);
}

}  // namespace asb::reference
