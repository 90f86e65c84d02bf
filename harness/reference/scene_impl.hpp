// The reference's scene (ReferenceScene::Impl) and what its traces use: the decoded BLASes and
// instances, the per-worker buffers and the state of one ray's walk. Internal to asb_reference.
//
// Where the tracer's parts are: scene_build.cpp builds the scene; trace.cpp traces a batch (its
// tables, and its rays in chunks on the worker threads); trace_ray.cpp one ray through the TLAS;
// walk.cpp one ray's walk of one instance's BLAS, and a group of rays walked in turn through a
// TLAS of one instance; candidates.cpp the candidates of one BLAS leaf, with the per-kind tests of
// primitives.hpp; watertight.cpp the grouping of shared edges and closed fans.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "reference/box_tests.hpp"
#include "reference/bvh.hpp"
#include "reference/constants.hpp"
#include "reference/decode.hpp"
#include "reference/geometry.hpp"
#include "reference/primitives.hpp"
#include "reference/reference.hpp"
#include "reference/watertight.hpp"

namespace asb::reference {

// Per-worker buffers, reused from ray to ray (no heap allocation per ray once they have grown).
struct TraceScratch {
    std::vector<Candidate> candidates;  // of the chunk being traced
    WatertightScratch watertight;       // the grouping of one ray and instance
    // Per candidate of `candidates`: for a non-grazing triangle that is ambiguous only through
    // the edge band (t clear of tmin and tmax), edge_info_near, the edges within T_pos (bit e: the
    // edge opposite V_e) and whether n . d < 0; else 0. Computed with the candidate.
    std::vector<uint8_t> edge_info;
    // The object-space frame of the last instance traced, reused while the direction repeats.
    RayFrame frame;
    bool frame_valid = false;
    // The same for the other rays of a group (trace_ray_group), whose candidates wait here until
    // those of the rays before them are complete.
    struct GroupRay {
        std::vector<Candidate> candidates;
        std::vector<uint8_t> edge_info;
        RayFrame frame;
        bool frame_valid = false;
    };
    static constexpr int group_size = 4;
    GroupRay group[group_size - 1];
};

struct RefBlas {
    std::vector<DecodedGeometry> geometries;
    struct Item {
        uint32_t geometry, primitive;
    };
    std::vector<Item> items;  // the active, non-degenerate primitives in BVH leaf order
    Bvh bvh;                  // its leaves index `items`
    double max_abs = 0;       // over all active vertex / box coordinates
    double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
    bool empty() const { return items.empty(); }
    // Kept for a rebuild: the active primitives in input order and their boxes.
    std::vector<Item> input_items;
    std::vector<BoxF> item_boxes;
};

struct RefInstance {
    uint32_t index = 0;
    const RefBlas* blas = nullptr;
    double m[12];     // row-major
    double inv[9];    // L^-1 row-major
    double inv_t[3];  // -L^-1 T
    double kappa = 1, inv_norm = 1;
};

struct ReferenceScene::Impl {
    const scene::Scene* scene = nullptr;
    std::vector<RefBlas> blases;         // by scene blas index
    std::vector<RefInstance> instances;  // active, non-empty, in TLAS leaf order
    std::vector<int32_t> instance_slot;  // by scene instance index: its entry in `instances`, or -1
    std::vector<scene::Instance> raw_instances;
    Bvh tlas;  // its leaves index `instances`

    // What every ray of a batch shares (trace.cpp's make_context).
    // What the rays of one argument set share (every ray of a batch without per-ray arguments).
    struct TraceContext {
        const scene::RayBatch* batch;
        ResolvedTolerances tol;
        scene::RayArguments args;  // as traced, unmasked
        uint32_t argument_set;     // ExpectedBatch::arguments index
        bool skip_triangles, skip_aabbs, no_shrink;
    };

    // Traces ray `index` of the batch into `out`, its candidates after those in scratch.candidates.
    void trace_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out, TraceScratch& scratch) const;
    // Where one ray's trace writes: its candidates with their edge_info (TraceScratch), and its
    // object-space frame, reused while the direction repeats (frame_valid).
    struct RayBuffers {
        std::vector<Candidate>* cands;
        std::vector<uint8_t>* edge_info;
        RayFrame* frame;
        bool* frame_valid;
    };
    struct WalkEntry {
        Bvh::Ref ref;
        double entry;  // where the ray enters the subtree's box (+inf: not met)
    };
    // One ray's traversal of one instance's BLAS, resumable step by step (advance), so that
    // several rays can be walked in turn: each step is a chain of dependent loads and compares,
    // and the other rays' steps fill the wait.
    struct InstanceWalk {
        const RefInstance* inst;
        PrimitiveRay ray;  // what the primitive tests of its leaves read
        const std::vector<Bvh::WideNode>* wide;
        double t_band;  // the band in t around a box: the T_pos part of any T_t inside the BLAS
        BoxRay4 box_ray4;
        float t_lo4, t_hi4;  // [tmin - t_band, t_far + t_band] rounded outward (t_hi4 follows t_far)
        WalkEntry stack[2 * Bvh::max_depth + 4];  // a step pushes at most 3 and covers 2 levels
        int sp;
        WalkEntry top;
        bool have;  // top is still to be visited
    };
    // Sets up the walk of `inst` (w.have false: nothing to walk, as when the object-space
    // direction is zero or the ray misses the BLAS's box).
    void begin_walk(const TraceContext& ctx, const RefInstance& inst, const scene::Ray& ray, double t_far,
                    RayBuffers& buf, InstanceWalk& w) const;
    // One step: a wide node's four subtrees, or a leaf's candidates; then the next pending subtree.
    void advance(const TraceContext& ctx, InstanceWalk& w, double& t_far, RayBuffers& buf,
                 bool& undefined) const;
    // Appends the candidates of one leaf's primitives; a certain confirmed hit shrinks t_far, and a
    // hit group past the table makes the ray undefined.
    void leaf_candidates(const TraceContext& ctx, const InstanceWalk& w, Bvh::Ref leaf, double& t_far,
                         RayBuffers& buf, bool& undefined) const;
    // Appends the candidates of one instance (a whole walk) to the ray's buffers.
    void instance_candidates(const TraceContext& ctx, const RefInstance& inst, const scene::Ray& ray,
                             double& t_far, RayBuffers& buf, bool& undefined) const;
    // Up to TraceScratch::group_size rays of a scene whose TLAS holds one instance, their walks in
    // turn; the same results as trace_ray for each, each ray's candidates after those before it.
    void trace_ray_group(const TraceContext& ctx, const uint32_t* indices, ExpectedRay* outs, int count,
                         TraceScratch& scratch) const;
    // trace_ray's parts: the ray's record and whether it is defined; its acceptable hits.
    bool begin_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out, size_t first) const;
    void finish_ray(const TraceContext& ctx, const scene::Ray& ray, ExpectedRay& out,
                    std::vector<Candidate>& cands, size_t first, double t_far, bool undefined) const;
};

}  // namespace asb::reference
