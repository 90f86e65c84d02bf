// Triangles: the exact intersection in ray space (triangle.hpp's tests lead to it) and
// reference.hpp's intersect_triangle.
#include "reference/triangle.hpp"

#include <algorithm>
#include <cmath>

#include "reference/constants.hpp"
#include "reference/decode.hpp"
#include "reference/geometry.hpp"
#include "reference/reference.hpp"

namespace asb::reference {

TriangleHit finish_intersection(const RayFrame& f, const ProjectedTriangle& q, const double n[3]) {
    TriangleHit h;
    h.n_dot_d = dot3(n, f.d);
    const double n_len = std::sqrt(dot3(n, n));
    h.cos_theta = n_len > 0 ? h.n_dot_d / (n_len * f.d_len) : 0.0;
    if (q.sum == 0 || n_len == 0) return h;
    h.plane_hit = true;
    const double b0 = q.w[0] / q.sum, b1 = q.w[1] / q.sum, b2 = q.w[2] / q.sum;
    h.u = b1;
    h.v = b2;
    double z[3];  // the vertices along the direction, in units of t
    for (int i = 0; i < 3; ++i) {
        const double r[3] = {q.v[3 * i] - f.o[0], q.v[3 * i + 1] - f.o[1], q.v[3 * i + 2] - f.o[2]};
        z[i] = dot3(r, f.d) / f.d_len2;
    }
    h.t = b0 * z[0] + b1 * z[1] + b2 * z[2];
    auto len2 = [](const double* a, const double* b) {
        const double dx = a[0] - b[0], dy = a[1] - b[1];
        return std::sqrt(dx * dx + dy * dy);
    };
    const double l0 = len2(q.p[1], q.p[2]), l1 = len2(q.p[2], q.p[0]), l2 = len2(q.p[0], q.p[1]);
    const double area2 = std::abs(q.sum);
    h.edge_distance[0] = l0 > 0 ? b0 * area2 / l0 : -inf;  // edge V1-V2
    h.edge_distance[1] = l1 > 0 ? b1 * area2 / l1 : -inf;  // edge V2-V0
    h.edge_distance[2] = l2 > 0 ? b2 * area2 / l2 : -inf;  // edge V0-V1
    h.min_altitude = area2 / std::max({l0, l1, l2});
    return h;
}

namespace {

// `v`: V0, V1, V2 as 9 consecutive doubles.
TriangleHit intersect_in_frame(const RayFrame& f, const double* v) {
    double n[3];
    triangle_normal(v, n);
    return finish_intersection(f, project_triangle(f, v), n);
}

}  // namespace

TriangleHit intersect_triangle(const double o[3], const double d[3], const double v0[3], const double v1[3],
                               const double v2[3]) {
    double v[9];
    for (int a = 0; a < 3; ++a) v[a] = v0[a], v[3 + a] = v1[a], v[6 + a] = v2[a];
    return intersect_in_frame(make_frame(o, d), v);
}

}  // namespace asb::reference
