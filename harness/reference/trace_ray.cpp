// One ray's trace: its record, the TLAS walk to the instances it may meet, each instance's
// candidates and watertight groups, and its acceptable committed hits (R5.5).
#include <algorithm>
#include <cmath>

#include "reference/box_tests.hpp"
#include "reference/scene_impl.hpp"
#include "reference/watertight.hpp"

namespace asb::reference {

namespace {

// R1.1: finite origin and direction, 0 <= tmin <= tmax and a non-zero direction (else UNDEF).
bool finite_ray(const scene::Ray& r) {
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(r.origin[a]) || !std::isfinite(r.direction[a])) return false;
    if (std::isnan(r.tmin) || std::isnan(r.tmax) || r.tmin < 0 || r.tmax < r.tmin) return false;
    return r.direction[0] != 0 || r.direction[1] != 0 || r.direction[2] != 0;
}

}  // namespace

bool ReferenceScene::Impl::begin_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out,
                                     size_t first) const {
    const scene::Ray& ray = ctx.batch->rays[index];
    out = ExpectedRay{};  // the result's storage is reused: every field is written here
    out.ray = index;
    out.arguments = ctx.argument_set;
    out.miss_shader = ctx.args.miss_index & miss_index_mask;
    out.first_candidate = static_cast<uint32_t>(first);
    out.watertight_t = inf;
    if (!finite_ray(ray) || out.miss_shader >= scene->sbt.miss_shaders) {
        out.undefined = 1;
        return false;
    }
    return true;
}

void ReferenceScene::Impl::trace_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out,
                                     TraceScratch& scratch) const {
    std::vector<Candidate>& cands = scratch.candidates;
    const size_t first = cands.size();
    if (!begin_ray(ctx, index, out, first)) return;
    const scene::Ray& ray = ctx.batch->rays[index];
    const uint32_t cull_mask = ctx.args.cull_mask & cull_mask_mask;
    RayBuffers buf{&scratch.candidates, &scratch.edge_info, &scratch.frame, &scratch.frame_valid};
    double t_far = ray.tmax;
    bool undefined = false;
    if (!instances.empty() && cull_mask != 0) {
        const WorldRay world = world_ray(ray);
        // A box is entered while the ray meets it within the band, t_far as it is when the box is
        // reached (so a box that was met when pushed is tested again when popped).
        struct Pending {
            Bvh::Ref ref;
            BoxF box;
        };
        Pending stack[Bvh::max_depth + 2];
        int sp = 0;
        stack[sp++] = {tlas.root, tlas.root_box};
        while (sp > 0) {
            const Pending top = stack[--sp];
            if (!instance_box_met(world, ray, top.box, t_far)) continue;
            const Bvh::Ref ref = top.ref;
            if (ref.count == 0) {
                const Bvh::Node& node = tlas.nodes[ref.first];
                for (int c = 1; c >= 0; --c) {
                    Pending child{node.child[c], {}};
                    for (int a = 0; a < 3; ++a)
                        child.box.lo[a] = node.box[a][0][c], child.box.hi[a] = node.box[a][1][c];
                    stack[sp++] = child;
                }
                continue;
            }
            for (uint32_t i = ref.first; i < ref.first + ref.count; ++i) {
                const RefInstance& inst = instances[i];
                if ((raw_instances[inst.index].mask & cull_mask) == 0) continue;
                const size_t inst_first = cands.size();
                instance_candidates(ctx, inst, ray, t_far, buf, undefined);
                if (cands.size() - inst_first >= 2)
                    watertight(inst.blas->geometries, first, inst_first, cands, scratch.edge_info,
                               scratch.watertight, out.watertight_t);
            }
        }
    }
    finish_ray(ctx, ray, out, cands, first, t_far, undefined);
}

void ReferenceScene::Impl::finish_ray(const TraceContext& ctx, const scene::Ray& ray, ExpectedRay& out,
                                      std::vector<Candidate>& cands, size_t first, double t_far,
                                      bool undefined) const {
    out.candidates_complete_to = ctx.no_shrink ? ray.tmax : t_far;
    out.candidate_count = static_cast<uint32_t>(cands.size() - first);
    if (undefined) {
        out.undefined = 1;
        return;
    }
    // The acceptable committed hits (R5.5).
    double t_best = inf, tol_best = 0;
    bool any_terminate = false;
    for (size_t k = first; k < cands.size(); ++k) {
        const Candidate& c = cands[k];
        const bool viable = c.exists && c.confirmed && (c.dropped == DropReason::none || !c.drop_certain);
        if (!viable) continue;
        if (c.any_hit == AnyHitBehaviour::terminate) any_terminate = true;
        if (c.certain && c.dropped == DropReason::none && c.t < t_best) t_best = c.t, tol_best = c.t_tol;
    }
    const bool first_hit = ctx.args.flags & model::ray_flag::terminate_on_first_hit;
    out.miss_allowed = t_best == inf;
    out.terminate_possible = first_hit || any_terminate;
    for (size_t k = first; k < cands.size(); ++k) {
        Candidate& c = cands[k];
        const bool viable = c.exists && c.confirmed && (c.dropped == DropReason::none || !c.drop_certain);
        if (!viable) continue;
        const bool close = c.t <= t_best + 2 * std::max(c.t_tol, tol_best);
        if (first_hit || close || c.any_hit == AnyHitBehaviour::terminate) {
            c.acceptable = 1;
            ++out.acceptable_count;
        }
    }
}

}  // namespace asb::reference
