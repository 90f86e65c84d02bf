// Named constants of the reference: the bit widths the Vulkan spec gives its fields, and the
// figures of the tolerance model (section T of docs/oracle.md). Internal to asb_reference.
#pragma once

#include <cstdint>
#include <limits>

#include "model/spec_widths.hpp"

namespace asb::reference {

// ---- Bit widths of the spec (model/spec_widths.hpp) -----------------------------------------
using model::cull_mask_mask;
using model::instance_custom_index_mask;
using model::instance_flags_mask;
using model::instance_mask_mask;
using model::instance_sbt_offset_mask;
using model::low_bits;
using model::miss_index_mask;
using model::sbt_record_offset_mask;
using model::sbt_record_stride_mask;

// ---- Arithmetic ----------------------------------------------------------------------------
inline constexpr double eps32 = 1.0 / 8388608.0;  // 2^-23, the fp32 epsilon (section T's ε)
inline constexpr double inf = std::numeric_limits<double>::infinity();
// Positive, far below any tolerance and far above the subnormals: keeps a divisor or a pad
// non-zero where the exact value may be zero (a box coordinate of 0, a tangent sphere).
inline constexpr double tiny = 1e-300;

// ---- Tolerance model (section T) -----------------------------------------------------------
// K_pos (T_pos = K_pos ε S κ): strict and lenient.
inline constexpr double k_pos_strict = 64.0;
inline constexpr double k_pos_lenient = 256.0;
// T_xform, added to every T_pos of an instance (section T): an implementation moves the ray into
// object space with the fp32 instance matrix, o' = W o + w, W = L^-1 and w = -L^-1 T computed in
// fp32 (or the geometry into world space, L v + T). Each component of o' is then within
// (gamma_4 + gamma_3) ||L^-1||inf (|o|inf + |T|inf) <= 8u (...) = 4 eps (...) of the exact one (u = 2^-24:
// gamma_4 for W o + w, three products and three sums deep; gamma_3 for w = -L^-1 T), apart from
// the error of L^-1 itself, which is at the scale of o' and in T_pos's k_pos eps kappa S already.
// An origin off by d (|d|inf <= that) moves the ray's position across the triangle's plane by at
// most |d|_2 <= sqrt(3) |d|inf.
inline constexpr double xform_scale = 4 * eps32 * 1.7320508075688772;
// T_bary's absolute floor (CTS parity).
inline constexpr double bary_floor = 1e-3;
// T_t = T_pos / (|d| max(|cos θ|, t_cos_floor)) + t_relative |t|: no T_t exceeds
// t_cos_floor_inverse T_pos / |d| + t_relative |t| (+ the floor t_abs), which the bands of the
// traversal (InstanceWalk::t_band, the shrinking of t_far) use.
inline constexpr double t_cos_floor = 1e-3;
inline constexpr double t_cos_floor_inverse = 1e3;  // 1 / t_cos_floor
inline constexpr double t_relative = 1e-6;
// A grazing triangle (|cos θ| <= T_face, where hit and miss are MAY) stays a candidate up to this
// many T_pos outside its edges.
inline constexpr double grazing_edge_band_scale = 1e3;
// ObjectToWorld: within o2w_ulps ulp of max|M| (section T, exact fields).
inline constexpr double o2w_ulps = 2.0;
// T_mat = 16 ε κ ||L^-1|| (magnitude), with the CTS floor 4 / 2^20 (its fixed point x2^20).
inline constexpr double t_mat_scale = 16 * eps32;
inline constexpr double t_mat_floor = 4.0 / 1048576.0;
// Procedural shapes: the intersection shader computes them in fp32. Its t is within
// procedural_t_rounding |t| of the exact one; a sphere's discriminant within sphere_disc_rounding
// of the magnitude of its terms; its attributes within procedural_attr_slack beyond what T_pos
// propagates to them.
inline constexpr double procedural_t_rounding = 4 * eps32;
inline constexpr double sphere_disc_rounding = 8 * eps32;
inline constexpr double procedural_attr_slack = 1e-6;
// The attribute tolerance of a box report whose face is tied: larger than any difference of two
// attributes in [0, 1], so the attributes are not checked.
inline constexpr double attr_unchecked = 2.0;

// ---- TLAS culling --------------------------------------------------------------------------
// Instance boxes are the fp32 bounds of transformed BLAS bounds; the TLAS walk only culls, with
// margins generous beside any rounding: a pad of world_pad_relative (|o| + 1)(1 + |box|) and a t
// band of tlas_t_band_relative (|t_far| + 1).
inline constexpr double world_pad_relative = 1e-5;
inline constexpr double tlas_t_band_relative = 1e-3;

}  // namespace asb::reference
