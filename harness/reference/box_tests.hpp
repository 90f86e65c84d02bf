// The conservative box tests of the reference's traversals: one box in double (BoxRay; the TLAS's
// instance boxes, WorldRay) and four boxes at once in fp32 (BoxRay4, the BLAS walk's wide nodes). They only
// cull: a box they miss holds nothing the exact tests could find. Internal to asb_reference.
#pragma once

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "reference/bvh.hpp"
#include "reference/constants.hpp"
#include "reference/geometry.hpp"
#include "scene/scene.hpp"

namespace asb::reference {

// A ray set up for conservative box tests against boxes grown by a fixed pad: per axis, the
// reciprocal direction (+-inf for a zero component), which side of a box it meets first, and the
// origin shifted by the pad so that no test needs it. Branch free: a zero direction component
// gives +-inf (outside the slab: a miss) or NaN (on its boundary: inside, which the min/max below
// ignore, as they return their first argument when the second is NaN).
struct BoxRay {
    double inv_d[3];
    double o_near[3], o_far[3];  // origin + pad toward the near and the far side
    int near_hi[3];              // the near side is the box's hi (the direction is negative)
};

// `inv_d`: 1 / the direction, per axis (RayFrame::inv_d).
inline BoxRay make_box_ray(const double o[3], const double inv_d[3], double pad) {
    BoxRay r;
    for (int a = 0; a < 3; ++a) {
        r.inv_d[a] = inv_d[a];
        r.near_hi[a] = std::signbit(r.inv_d[a]) ? 1 : 0;
        // near side lo: lo - pad - o = lo - (o + pad); near side hi: hi + pad - o = hi - (o - pad).
        r.o_near[a] = r.near_hi[a] ? o[a] - pad : o[a] + pad;
        r.o_far[a] = r.near_hi[a] ? o[a] + pad : o[a] - pad;
    }
    return r;
}

// Where the ray enters the box [lo, hi] grown by the pad of `r`, clipped to [t_lo, t_hi]; +inf when
// it misses it.
inline double box_entry(const BoxRay& r, const float lo[3], const float hi[3], double t_lo, double t_hi) {
    double te = t_lo, tx = t_hi;
    for (int a = 0; a < 3; ++a) {
        const float* near = r.near_hi[a] ? hi : lo;
        const float* far = r.near_hi[a] ? lo : hi;
        te = std::max(te, (double{near[a]} - r.o_near[a]) * r.inv_d[a]);
        tx = std::min(tx, (double{far[a]} - r.o_far[a]) * r.inv_d[a]);
    }
    return te <= tx ? te : inf;
}

// The ray of a BLAS traversal in fp32, for testing four boxes at once in the lanes of one SSE
// register (every x86-64 processor has SSE). Conservative like BoxRay: its pad is the box pad
// plus a margin that covers every fp32 rounding of the test (see make_box_ray4), so a box the
// exact test meets within the pad is met here too.
struct BoxRay4 {
    float inv_d[3];
    float o_near[3], o_far[3];
    int near_hi[3];
};

// A float below (above) x: x rounded to fp32, moved by 2^-22 of itself (beyond the 2^-24 of the
// rounding) and by the least normal float 2^-126 (for x near 0).
inline float float_down(double x) {  // a float <= x (x not NaN)
    const auto f = static_cast<float>(x);
    return f - std::abs(f) * 0x1p-22f - 0x1p-126f;
}
inline float float_up(double x) {  // a float >= x
    const auto f = static_cast<float>(x);
    return f + std::abs(f) * 0x1p-22f + 0x1p-126f;
}

// `magnitude` bounds |o| and every box coordinate; `t_max` the largest t_hi of the traversal.
// fp32 rounds the shifted origin, the difference to a box side, the reciprocal and their product,
// each by at most 2^-24 relative: in distance along an axis, within 8 eps32 (magnitude + pad) in
// all, which the margin covers four times over. A direction component whose reciprocal overflows
// fp32 is tested as zero (the slab, grown by how far the ray moves along it up to t_max).
inline BoxRay4 make_box_ray4(const double o[3], const double inv_d[3], double pad, double magnitude,
                             double t_max) {
    BoxRay4 r;
    const double margin = 32 * eps32 * (magnitude + pad);
    for (int a = 0; a < 3; ++a) {
        double axis_pad = pad + margin;
        r.inv_d[a] = static_cast<float>(inv_d[a]);
        if (std::isinf(r.inv_d[a]) && !std::isinf(inv_d[a])) axis_pad += t_max / std::abs(inv_d[a]);
        r.near_hi[a] = std::signbit(r.inv_d[a]) ? 1 : 0;
        r.o_near[a] = static_cast<float>(r.near_hi[a] ? o[a] - axis_pad : o[a] + axis_pad);
        r.o_far[a] = static_cast<float>(r.near_hi[a] ? o[a] + axis_pad : o[a] - axis_pad);
    }
    return r;
}

#if defined(__SSE2__)
using Lanes4 = __m128;
#else
struct Lanes4 {
    float v[4];
};
#endif

// Which of four boxes the ray meets within [t_lo, t_hi] (lanes not in `used` never), as bits, and
// where it enters them (te_lanes, of the lanes met). load(a, side) gives the four boxes' lo (side
// 0) or hi (side 1) coordinates on axis a.
template <typename Load>
unsigned box_entries4(const BoxRay4& r, const Load& load, float t_lo, float t_hi, unsigned used,
                      float te_lanes[4]) {
    unsigned met = 0;
#if defined(__SSE2__)
    __m128 te = _mm_set1_ps(t_lo), tx = _mm_set1_ps(t_hi);
    for (int a = 0; a < 3; ++a) {
        const __m128 inv = _mm_set1_ps(r.inv_d[a]);
        // max/min return their second operand when either is NaN: te and tx stay as they were.
        te = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(load(a, r.near_hi[a]), _mm_set1_ps(r.o_near[a])), inv), te);
        tx = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(load(a, 1 - r.near_hi[a]), _mm_set1_ps(r.o_far[a])), inv), tx);
    }
    met = static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(te, tx))) & used;
    _mm_storeu_ps(te_lanes, te);
#else
    float tx_lanes[4];
    for (int lane = 0; lane < 4; ++lane) te_lanes[lane] = t_lo, tx_lanes[lane] = t_hi;
    for (int a = 0; a < 3; ++a) {
        const Lanes4 near = load(a, r.near_hi[a]), far = load(a, 1 - r.near_hi[a]);
        for (int lane = 0; lane < 4; ++lane) {
            const float tn = (near.v[lane] - r.o_near[a]) * r.inv_d[a];
            const float tf = (far.v[lane] - r.o_far[a]) * r.inv_d[a];
            te_lanes[lane] = tn > te_lanes[lane] ? tn : te_lanes[lane];  // a NaN leaves them as they were
            tx_lanes[lane] = tf < tx_lanes[lane] ? tf : tx_lanes[lane];
        }
    }
    for (int lane = 0; lane < 4; ++lane)
        if (te_lanes[lane] <= tx_lanes[lane]) met |= 1u << lane;
    met &= used;
#endif
    return met;
}

// The subtrees of a wide node as four lanes: which the ray meets within [t_lo, t_hi], as bits, and
// where it enters their boxes (entry, of the lanes met).
inline unsigned wide_entries(const BoxRay4& r, const Bvh::WideNode& node, float t_lo, float t_hi,
                             float entry[4]) {
    unsigned used = 0;
    for (int lane = 0; lane < 4; ++lane) used |= node.child[lane].count != Bvh::unused_lane ? 1u << lane : 0u;
#if defined(__SSE2__)
    return box_entries4(
        r, [&](int a, int side) { return _mm_load_ps(node.box[a][side]); }, t_lo, t_hi, used, entry);
#else
    return box_entries4(
        r,
        [&](int a, int side) {
            Lanes4 l;
            for (int lane = 0; lane < 4; ++lane) l.v[lane] = node.box[a][side][lane];
            return l;
        },
        t_lo, t_hi, used, entry);
#endif
}

// The TLAS walk's test of an instance box: met within a band that grows with the box's magnitude
// and the origin's, t_far as it is when the box is reached.
struct WorldRay {
    double o[3], inv_d[3];
    double world_pad;
};
inline WorldRay world_ray(const scene::Ray& ray) {
    WorldRay w;
    for (int a = 0; a < 3; ++a) w.o[a] = ray.origin[a], w.inv_d[a] = 1.0 / double{ray.direction[a]};
    w.world_pad = world_pad_relative * (max_abs3(w.o) + 1.0);
    return w;
}
inline bool instance_box_met(const WorldRay& w, const scene::Ray& ray, const BoxF& b, double t_far) {
    const double band = tlas_t_band_relative * (std::abs(t_far) + 1.0);
    const double pad = w.world_pad * (1 + max_abs3(b.lo) + max_abs3(b.hi));
    return box_entry(make_box_ray(w.o, w.inv_d, pad), b.lo, b.hi, ray.tmin - band, t_far + band) < inf;
}

}  // namespace asb::reference
