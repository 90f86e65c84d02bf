// The CPU reference tracer: decodes the exact bytes the device sees (scene.hpp) and computes, in
// double precision, the SET of acceptable outcomes of every ray per docs/oracle.md
// (rules R1..R7, tolerance model T). No Vulkan, no JSON.
//
// Procedural shapes (model::AabbShape) that the intersection probe computes in fp32 and the
// reference in double, in OBJECT space (o = gl_ObjectRayOriginEXT, d = gl_ObjectRayDirectionEXT,
// tmin = gl_RayTminEXT, tmax = gl_RayTmaxEXT at the time of the report, box = [lo, hi]):
//
//   box: per axis a: if d[a] == 0 the slab is (-inf, +inf) when lo[a] <= o[a] <= hi[a], else no hit;
//        otherwise t0 = (lo[a]-o[a])/d[a], t1 = (hi[a]-o[a])/d[a], near = min(t0,t1), far = max(t0,t1).
//        t_enter = max over axes of near, t_exit = min over axes of far; enter_axis = the axis giving
//        t_enter (the lowest such axis on an exact tie; the reference accepts any tied axis).
//        t_hit = max(t_enter, tmin); reported when t_hit <= min(t_exit, tmax).
//        hit kind: when t_enter >= tmin, 2*enter_axis + (d[enter_axis] < 0 ? 1 : 0), i.e.
//        0 = entered through the -X face (lo.x), 1 = +X face (hi.x), 2 = -Y, 3 = +Y, 4 = -Z, 5 = +Z;
//        when t_enter < tmin (the ray starts inside, t_hit = tmin): 6.
//        attributes: p = o + t_hit*d, q = (p - lo)/(hi - lo) per axis (0 where hi == lo);
//        faces of axis a report (q[(a+1)%3], q[(a+2)%3]); kind 6 reports (q.x, q.y).
//   sphere: centre c = (lo+hi)/2, radius r = min over axes of (hi-lo)/2. oc = o - c,
//        a = dot(d,d), b = dot(oc,d), k = dot(oc,oc) - r*r, disc = b*b - a*k; no hit if disc < 0;
//        t0 = (-b - sqrt(disc))/a, t1 = (-b + sqrt(disc))/a.
//        If tmin <= t0 <= tmax: t_hit = t0, hit kind 0 (entering from outside);
//        else if tmin <= t1 <= tmax: t_hit = t1, hit kind 1 (leaving, from inside); else no hit.
//        attributes: n = (o + t_hit*d - c)/r, reported as (n.x, n.y).
//   reports (custom): no shape; the case's reports of the primitive, in order (model::ProceduralReport).
//        Report i is a hit when tmin <= t_i <= the current tmax: t_far starts at tmax and every
//        accepted report (opaque, or any-hit accepting or terminating) lowers it to t_i, so a later
//        report above it is no hit; an ignored one does not. The first accepted report under
//        TerminateOnFirstHit, or one whose any-hit terminates, ends the primitive's reports (the
//        intersection shader does not continue). Each report that may be a hit is a candidate with
//        t = t_i exactly (T_t = t_abs), hit kind exactly its kind, attributes (i, 8 + code), code 0
//        when the hit group's any-hit action applies and 1, 2, 3 for after_any_hit accept, ignore,
//        terminate; its any-hit behaviour is after_any_hit when given, else the hit group's.
// The comparator accepts the fp32 rounding of these: procedural t and attributes carry a tolerance
// (see Candidate::t_tol, attr_tol), and reports near the shape's boundary are ambiguous (MAY).
//
// Object-space quantities: with M the instance transform (fp32 3x4 row-major), L = M[0..2][0..2],
// T = column 3: O2W = M, W2O = [L^-1 | -L^-1 T], object ray o' = L^-1 (o - T), d' = L^-1 d.
// Tolerance on W2O and the object ray (T_mat): 16*eps*kappa*||L^-1||*(magnitude) with the CTS floor
// 4/2^20, where kappa = ||L||*||L^-1|| (inf-norm) and magnitude is 1 (linear part), |T| (translation),
// |o|+|T| (origin) or |d| (direction). O2W: within 2 ulp of max|M|.
// Barycentrics: hit attribute (u, v) with p = (1-u-v) V0 + u V1 + v V2 (V0 = first index).
#pragma once

#include "io/digest.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/case_model.hpp"
#include "scene/scene.hpp"

namespace asb::reference {

// What one trace sees: the scene, the BLAS state of every scene BLAS (index = scene blas index;
// nullptr or an out-of-range index: an empty BLAS) and the instances of the TLAS frame.
struct SceneState {
    const scene::Scene* scene = nullptr;
    std::vector<const scene::BlasState*> blas_states;
    const std::vector<scene::Instance>* instances = nullptr;
};

// The state of frame 0 with every BLAS as first built.
SceneState initial_state(const scene::Scene& s);

struct TraceOptions {
    model::Tolerances tolerances;
    std::optional<uint32_t> sample;  // check only this many rays, a reproducible sample
    uint64_t sample_seed = 1;
    // The probe sets do not change the expectation: one ExpectedBatch serves hit records, built-ins
    // and invocation logs alike (the comparator judges whichever record vectors are present).
    unsigned threads = 0;  // 0: from std::thread::hardware_concurrency
};

// Tolerance parameters after defaults (section T).
struct ResolvedTolerances {
    double k_pos = 256;      // 64 in strict mode unless given
    double t_abs = 0;        // absolute floor on T_t (CTS parity: 1e-3)
    double bary_abs = 1e-3;  // absolute floor on T_bary
    double face = 1e-5;      // T_face
    bool strict = false;
};
ResolvedTolerances resolve(const model::Tolerances& t);

inline constexpr uint32_t hit_kind_front_facing = 0xFE;
inline constexpr uint32_t hit_kind_back_facing = 0xFF;
inline constexpr uint32_t hit_kind_box_inside = 6;

// Acceptable hit kinds as a bit mask: bit k for procedural kind k (0..7), bit 8 for 0xFE, bit 9 for 0xFF;
// or, with bit 31 (hit_kind_exact), exactly the kind in the low 8 bits (a custom report's 0..255).
uint32_t hit_kind_bit(uint32_t hit_kind);
inline constexpr uint32_t hit_kind_exact = 0x80000000u;
inline bool accepts_hit_kind(uint32_t mask, uint32_t hit_kind) {
    if (mask & hit_kind_exact) return (mask & 0xFFu) == hit_kind;
    return (mask & hit_kind_bit(hit_kind)) != 0;
}

// Why a candidate cannot be the committed hit (Candidate::dropped); names the rule.
enum class DropReason : uint8_t {
    none = 0,
    face_culled,             // R5.3 face culling
    opacity_culled,          // R5.3 CullOpaque / CullNoOpaque
    ignored,                 // R5.4 any-hit ignored it
    no_intersection_shader,  // an AABB reached through a hit group without an intersection shader
};
const char* rule_of(DropReason r);

enum class AnyHitBehaviour : uint8_t {
    not_run = 0,  // opaque, or the hit group has no any-hit: any-hit MUST NOT run
    accept,
    ignore,
    terminate,
};

// One primitive the ray reaches (geometrically a candidate, certain or within an ambiguity band),
// in one instance, after mask/skip culling (which drop it entirely: it is then not listed).
struct Candidate {
    uint32_t instance_id = 0, geometry_index = 0, primitive_id = 0;
    uint32_t hit_group = 0;  // shader-record index (R5.6)
    uint32_t hit_kind_mask = 0;
    uint32_t watertight_group = 0;  // 0: none; equal non-zero values: one shared edge / closed fan
    uint8_t is_aabb = 0;
    uint8_t exists = 1;     // AABBs: the procedural shape is (possibly) reported; triangles: 1
    uint8_t certain = 0;    // existence is certain (outside every ambiguity band)
    uint8_t confirmed = 0;  // would be confirmed (opaque, any-hit accepts or terminates) unless dropped
    DropReason dropped = DropReason::none;
    uint8_t drop_certain = 1;  // the drop does not depend on an ambiguous facing
    AnyHitBehaviour any_hit = AnyHitBehaviour::not_run;
    uint8_t no_duplicate_any_hit = 0;
    uint8_t has_closest_hit = 0;  // the hit group has a closest-hit shader
    // AABBs: the closed box meets [tmin, tmax0]: 0 no, 1 certain, 2 within T_pos (MAY).
    uint8_t box_touch = 0;
    uint8_t acceptable = 0;   // may be the committed hit of its ray (R5.5)
    double t = 0, t_tol = 0;  // reference t (triangle or procedural hitT) and T_t
    double attr[2] = {0, 0};  // barycentrics (u, v) or procedural attributes
    double attr_tol = 0;
    // AABBs only: box_entry = max(t_enter, tmin) of the closed box.
    double box_entry = 0;
};

struct ExpectedRay {
    uint32_t ray = 0;                // index in the batch
    uint32_t arguments = 0;          // its traceRayEXT arguments: ExpectedBatch::arguments[arguments]
    uint8_t undefined = 0;           // UNDEF inputs (R1.1) or an SBT index past the table: skip
    uint8_t miss_allowed = 1;        // no certain confirmed candidate
    uint8_t terminate_possible = 0;  // TerminateOnFirstHit, or a terminating any-hit candidate
    uint32_t miss_shader = 0;        // missIndex & 0xFFFF
    double watertight_t = 0;         // a covered shared edge / closed fan SHOULD hit at <= this (inf: none)
    double candidates_complete_to = 0;  // candidates with t beyond this may be absent from the list
    uint32_t first_candidate = 0, candidate_count = 0;
    uint32_t acceptable_count = 0;  // candidates flagged Candidate::acceptable
};

// The per-instance data a stage reads (O2W, W2O) and the instance identity.
struct ExpectedInstance {
    uint8_t active = 0;         // a non-null BLAS reference
    uint32_t mask = 0;          // low 8 bits; visible to a ray when active and mask & its cull mask != 0
    uint32_t custom_index = 0;  // low 24 bits
    uint32_t sbt_offset = 0;
    uint32_t flags = 0;
    int32_t blas = -1;
    double o2w[12] = {};  // row-major 3x4 (M)
    double o2w_tol = 0;
    double w2o[12] = {};  // row-major 3x4 [L^-1 | -L^-1 T]
    double w2o_tol[12] = {};
    double kappa = 1, inv_norm = 1;
};

// The per-geometry data of one BLAS state, for rule naming and intersection MUST NOT checks.
struct ExpectedGeometry {
    uint8_t is_aabb = 0;
    uint32_t primitive_count = 0;
    std::vector<uint32_t> inactive;  // sorted primitive ids with NaN x
};
struct ExpectedBlas {
    std::vector<ExpectedGeometry> geometries;
};

// The traceRayEXT arguments of some of the batch's rays, as traced (bits above their widths
// included, model/spec_widths.hpp), and what their flags and the pipeline's skip.
struct ExpectedArguments {
    uint32_t flags = 0, cull_mask = 0xFF, sbt_offset = 0, sbt_stride = 1, miss_index = 0;
    uint8_t skip_triangles = 0, skip_aabbs = 0;  // SkipTriangles / SkipAABBs of the ray or the pipeline (R5.3)
};
// R3: an instance is visible to a ray when it is active and its mask shares a bit with the low 8
// bits of the ray's cull mask.
inline bool visible(const ExpectedInstance& i, const ExpectedArguments& a) {
    return i.active && (i.mask & a.cull_mask & 0xFFu) != 0;
}
// R5.3: a geometry is reachable unless the ray or the pipeline skips its kind.
inline bool reachable(const ExpectedGeometry& g, const ExpectedArguments& a) {
    return g.is_aabb ? !a.skip_aabbs : !a.skip_triangles;
}

struct ExpectedBatch {
    // The cached binary format (to_bytes); part of content_key, so a new version never reads old files.
    static constexpr uint32_t format_version = 7;
    io::Digest content_key;
    std::string batch;
    uint64_t ray_count = 0;
    uint32_t flags = 0, cull_mask = 0, pipeline_flags = 0, launch_width = 0, launch_height = 1;
    uint32_t miss_shader_count = 0;
    ResolvedTolerances tolerances;
    // The distinct argument sets of the rays: one for a batch without per-ray arguments.
    std::vector<ExpectedArguments> arguments;
    std::vector<ExpectedRay> rays;  // the checked rays, in ray order (all of them unless sampled)
    std::vector<Candidate> candidates;
    std::vector<ExpectedInstance> instances;
    std::vector<ExpectedBlas> blases;  // by scene BLAS index, the traced state
};

// Indices (into ExpectedBatch::candidates) of the candidates of `r` that may be its committed hit.
std::vector<uint32_t> acceptable(const ExpectedBatch& b, const ExpectedRay& r);

std::vector<std::byte> to_bytes(const ExpectedBatch& b);
// Throws std::runtime_error on a wrong magic, version or truncated input.
ExpectedBatch from_bytes(std::span<const std::byte> bytes);

// A 128-bit key of every input of a trace (geometry bytes, instances, SBT, rays, options and the
// format version), for caching.
io::Digest content_key(const SceneState& state, const scene::RayBatch& batch, const TraceOptions& options);

struct ObjectRay {
    double origin[3], direction[3];
    double origin_tol, direction_tol;
};
ObjectRay object_ray(const ExpectedInstance& inst, const scene::Ray& world_ray);

// The any-hit oracle (R5.4) of one ray given the observed committed t (+inf on a miss) and whether the
// ray was terminated (TerminateOnFirstHit or a terminating any-hit committed).
enum class Obligation : uint8_t { must_not, may, must };
Obligation any_hit_obligation(const ExpectedRay& ray, const ExpectedBatch& batch, const Candidate& c,
                              double committed_t, bool terminated);
// R4: the intersection shader MUST have run for this AABB candidate.
bool intersection_required(const ExpectedRay& ray, const Candidate& c, double committed_t, bool terminated);

// Double-precision ray-triangle result in ray space (exposed for tests).
struct TriangleHit {
    bool plane_hit = false;  // the ray is not parallel to the plane
    double t = 0, u = 0, v = 0;
    double edge_distance[3] = {0, 0, 0};  // signed 2D distance to the edges (positive inside)
    double min_altitude = 0;
    double n_dot_d = 0;    // dot(cross(v1-v0, v2-v0), d) (front facing when < 0)
    double cos_theta = 0;  // n_hat . d_hat
};
TriangleHit intersect_triangle(const double o[3], const double d[3], const double v0[3], const double v1[3],
                               const double v2[3]);

class ReferenceScene {
  public:
    explicit ReferenceScene(const SceneState& state);
    ~ReferenceScene();
    ReferenceScene(const ReferenceScene&) = delete;
    ReferenceScene& operator=(const ReferenceScene&) = delete;

    // Builds the scene of `state` again into the storage of the last build (as a device builds
    // into an acceleration structure it owns): a rebuild of the same scene allocates nothing.
    void rebuild(const SceneState& state);

    ExpectedBatch trace(const scene::RayBatch& batch, const TraceOptions& options) const;
    // The same result, written over `out`, whose storage is reused: repeated traces (a timed
    // benchmark) allocate and fault in no fresh memory, as a device writes a buffer it owns.
    void trace(const scene::RayBatch& batch, const TraceOptions& options, ExpectedBatch& out) const;
    uint64_t active_primitive_count() const;

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace asb::reference
