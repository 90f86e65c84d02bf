// Double-precision vector helpers and the ray-space frame of the reference's intersection tests.
// Internal to asb_reference.
#pragma once

#include <algorithm>
#include <cmath>

namespace asb::reference {

inline double dot3(const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline void cross3(const double* a, const double* b, double* out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}
inline double max_abs3(const double* a) {
    return std::max({std::abs(a[0]), std::abs(a[1]), std::abs(a[2])});
}
inline double max_abs3(const float* a) {
    return std::max({std::abs(double{a[0]}), std::abs(double{a[1]}), std::abs(double{a[2]})});
}

// A ray with its ray-space basis (e1, e2 orthonormal, perpendicular to d).
struct RayFrame {
    double o[3], d[3];
    double inv_d[3];
    double d_len2 = 0, d_len = 0;
    double e1[3], e2[3];
};

inline RayFrame make_frame(const double o[3], const double d[3]) {
    RayFrame f;
    for (int a = 0; a < 3; ++a) f.o[a] = o[a], f.d[a] = d[a], f.inv_d[a] = 1.0 / d[a];
    f.d_len2 = dot3(d, d);
    f.d_len = std::sqrt(f.d_len2);
    const double dn[3] = {d[0] / f.d_len, d[1] / f.d_len, d[2] / f.d_len};
    int smallest = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(dn[a]) < std::abs(dn[smallest])) smallest = a;
    double axis[3] = {0, 0, 0};
    axis[smallest] = 1;
    cross3(dn, axis, f.e1);
    const double l = std::sqrt(dot3(f.e1, f.e1));
    for (double& c : f.e1) c /= l;
    cross3(dn, f.e1, f.e2);
    return f;
}

}  // namespace asb::reference
