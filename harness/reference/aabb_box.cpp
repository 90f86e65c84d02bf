// The box shape of an AABB (model::AabbShape::box): the intersection shader reports where the ray
// enters the box, or tmin when it starts inside (reference.hpp gives its hit kinds and attributes).
#include "reference/aabb.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace asb::reference {

void box_report(const PrimitiveRay& r, const AabbTouch& touch, const double* box, Candidate& c) {
    const RayFrame& f = *r.f;
    const double t_pos = touch.t_pos, tmin = r.tmin, tmax0 = r.tmax0;
    // The exact box when it meets the ray; else the grown one, whose entry the shader may report.
    const Slab& s = touch.exact_touch ? touch.exact : touch.enlarged;
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (s.near_t[a] > s.near_t[axis]) axis = a;
    const double t_hit = std::max(s.t_enter, tmin);
    const double dmin = std::max(std::abs(f.d[axis]), tiny);
    const double tol = t_pos / dmin + procedural_t_rounding * std::abs(t_hit) + r.tol->t_abs;
    c.t = t_hit;
    c.t_tol = tol;
    // Every face the ray may enter through within the tolerance, and inside when it may start so.
    uint32_t kinds = 0;
    if (s.t_enter < tmin + tol) kinds |= hit_kind_bit(hit_kind_box_inside);
    if (s.t_enter > tmin - tol)
        for (int a = 0; a < 3; ++a)
            if (f.d[a] != 0 && s.near_t[a] >= s.t_enter - t_pos / std::abs(f.d[a]) - tol)
                kinds |= hit_kind_bit(2 * a + (f.d[a] < 0 ? 1 : 0));
    c.hit_kind_mask = kinds;
    const bool kind_fixed = std::popcount(kinds) == 1;
    const int kind_axis = s.t_enter < tmin ? -1 : axis;
    double p[3], q[3];
    double attr_tol = 0;
    for (int a = 0; a < 3; ++a) {
        p[a] = f.o[a] + t_hit * f.d[a];
        const double ext = box[3 + a] - box[a];
        q[a] = ext > 0 ? (p[a] - box[a]) / ext : 0.0;
        if (ext > 0) attr_tol = std::max(attr_tol, (t_pos + std::abs(f.d[a]) * tol) / ext);
    }
    if (kind_axis < 0) {
        c.attr[0] = q[0], c.attr[1] = q[1];
    } else {
        c.attr[0] = q[(kind_axis + 1) % 3], c.attr[1] = q[(kind_axis + 2) % 3];
    }
    c.attr_tol = kind_fixed ? attr_tol + procedural_attr_slack : attr_unchecked;
    c.exists = 1;
    const Slab& exact = touch.exact;
    const Slab& shrunk = touch.shrunk;
    c.certain = touch.robust && touch.exact_touch && t_hit < tmax0 - tol &&
                (shrunk.t_exit - shrunk.t_enter) > 0 && exact.t_exit > tmin + tol;
}

}  // namespace asb::reference
