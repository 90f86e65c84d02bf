// The sphere shape of an AABB (model::AabbShape::sphere): the sphere inscribed in the box, its
// roots reported as reference.hpp describes (the nearer root in [tmin, tmax], entering or leaving).
#include "reference/aabb.hpp"

#include <algorithm>
#include <cmath>

namespace asb::reference {

std::optional<Candidate> sphere_reports(const PrimitiveRay& r, double t_pos, const double* box,
                                        Candidate& c) {
    const RayFrame& f = *r.f;
    const double tmin = r.tmin, tmax0 = r.tmax0;
    double cen[3], oc[3];
    double radius = inf;
    for (int a = 0; a < 3; ++a) {
        cen[a] = 0.5 * (box[a] + box[3 + a]);
        radius = std::min(radius, 0.5 * (box[3 + a] - box[a]));
        oc[a] = f.o[a] - cen[a];
    }
    // The quadratic and how far T_pos and the shader's fp32 rounding may move its discriminant.
    const double aa = f.d_len2, bb = dot3(oc, f.d), kk = dot3(oc, oc) - radius * radius;
    const double disc = bb * bb - aa * kk;
    const double oc_len = std::sqrt(dot3(oc, oc));
    const double db = f.d_len * t_pos, dk = 2 * oc_len * t_pos + t_pos * t_pos;
    const double ddisc = 2 * std::abs(bb) * db + aa * dk +
                         sphere_disc_rounding * (bb * bb + aa * (oc_len * oc_len + radius * radius));
    if (!(disc >= -ddisc && radius > 0)) return std::nullopt;  // (NaN: no report either)
    const double sq = std::sqrt(std::max(disc, 0.0));
    const double dsq = std::min(ddisc / (2 * std::max(sq, tiny)), std::sqrt(ddisc));
    const double roots[2] = {(-bb - sq) / aa, (-bb + sq) / aa};
    const bool disc_certain = disc > ddisc;
    double tol[2];
    bool possible[2], certain[2];
    for (int root = 0; root < 2; ++root) {
        tol[root] = (db + dsq) / aa + procedural_t_rounding * std::abs(roots[root]) + r.tol->t_abs;
        possible[root] = roots[root] >= tmin - tol[root] && roots[root] <= tmax0 + tol[root];
        certain[root] = disc_certain && roots[root] > tmin + tol[root] && roots[root] < tmax0 - tol[root];
    }
    // The far root is reported only when the near one is not (certainly) in range.
    possible[1] = possible[1] && !certain[0];
    certain[1] = certain[1] && !possible[0];
    // Either root that may be reported is an entry: the first in `c`, the other returned.
    std::optional<Candidate> second_root;
    bool first_root = true;
    for (int root = 0; root < 2; ++root) {
        if (!possible[root]) continue;
        Candidate alt = c;
        alt.exists = 1;
        alt.certain = certain[root];
        alt.t = roots[root];
        alt.t_tol = tol[root];
        alt.hit_kind_mask = hit_kind_bit(static_cast<uint32_t>(root));
        for (int ax = 0; ax < 2; ++ax) alt.attr[ax] = (f.o[ax] + roots[root] * f.d[ax] - cen[ax]) / radius;
        alt.attr_tol = (t_pos + f.d_len * tol[root]) / radius + procedural_attr_slack;
        if (first_root) {
            c = alt;
            first_root = false;
        } else {
            alt.box_touch = 0;  // the intersection obligation stays with the first entry
            second_root = alt;
        }
    }
    return second_root;
}

}  // namespace asb::reference
