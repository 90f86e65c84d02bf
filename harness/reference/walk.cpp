// The walks of BLASes: one ray's walk of one instance's BLAS (its set-up in object space, and its
// steps down the wide BVH, nearest subtree first, each leaf's candidates made as it is reached:
// candidates.cpp), and a group of rays through a TLAS of one instance, their walks' steps in turn.
// (trace_ray_group is here, beside the steps it interleaves, so that they are inlined into it.)
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

#include "reference/box_tests.hpp"
#include "reference/scene_impl.hpp"
#include "reference/watertight.hpp"

namespace asb::reference {

void ReferenceScene::Impl::begin_walk(const TraceContext& ctx, const RefInstance& inst, const scene::Ray& ray,
                                      double t_far, RayBuffers& buf, InstanceWalk& w) const {
    const RefBlas& rb = *inst.blas;
    double o[3], d[3];
    for (int r = 0; r < 3; ++r) {
        o[r] = inst.inv_t[r];
        d[r] = 0;
        for (int c = 0; c < 3; ++c)
            o[r] += inst.inv[3 * r + c] * ray.origin[c], d[r] += inst.inv[3 * r + c] * ray.direction[c];
    }
    if (d[0] == 0 && d[1] == 0 && d[2] == 0) {
        w.have = false;
        return;
    }
    RayFrame& frame = *buf.frame;
    if (*buf.frame_valid && std::memcmp(frame.d, d, sizeof d) == 0) {  // bitwise: -0 and +0 differ in 1/d
        for (int a = 0; a < 3; ++a) frame.o[a] = o[a];
    } else {
        frame = make_frame(o, d);
        *buf.frame_valid = true;
    }
    const RayFrame& f = frame;
    w.inst = &inst;
    w.ray.f = &frame;
    w.ray.tol = &ctx.tol;
    w.wide = &rb.bvh.wide;
    w.ray.k_eps_kappa = ctx.tol.k_pos * eps32 * inst.kappa;
    w.ray.o_abs = max_abs3(o);
    // T_xform (constants.hpp): what the fp32 transform of a world origin this large, through a
    // translation this large, may move the object ray by.
    const double* m = inst.m;
    const double translation = std::max({std::abs(m[3]), std::abs(m[7]), std::abs(m[11])});
    w.ray.t_xform = xform_scale * inst.inv_norm * (max_abs3(ray.origin) + translation);
    // Bound on T_pos for anything inside the BLAS: S <= |o| + 2 max|V| (|t d| <= |o| + max|V| inside).
    w.ray.pad = w.ray.k_eps_kappa * 2 * (w.ray.o_abs + rb.max_abs) + w.ray.t_xform + tiny;
    w.t_band = t_cos_floor_inverse * w.ray.pad / f.d_len;
    w.ray.tmin = ray.tmin;
    w.ray.tmax0 = ray.tmax;
    // Nearest child first, so that t_far shrinks early. A node is entered while the ray meets its
    // box (grown by pad) within [tmin - t_band, t_far + t_band], t_far as it is when the node is
    // reached.
    const double t_lo = w.ray.tmin - w.t_band;
    w.box_ray4 = make_box_ray4(f.o, f.inv_d, w.ray.pad, w.ray.o_abs + rb.max_abs, t_far + w.t_band);
    w.t_lo4 = float_down(t_lo);
    w.t_hi4 = float_up(t_far + w.t_band);
    w.sp = 0;
    const BoxRay box_ray = make_box_ray(f.o, f.inv_d, w.ray.pad);
    w.top = {rb.bvh.root, box_entry(box_ray, rb.bvh.root_box.lo, rb.bvh.root_box.hi, t_lo, t_far + w.t_band)};
    w.have = w.top.entry < inf;
}

// (Inline: a step is the inner loop of every walk, and both its callers are in this file.)
inline void ReferenceScene::Impl::advance(const TraceContext& ctx, InstanceWalk& w, double& t_far,
                                          RayBuffers& buf, bool& undefined) const {
    if (w.top.ref.count == 0) {
        // Two levels a step, through the wide nodes: the subtrees one or two levels down (the
        // grandchildren under an interior child, whose own box is not tested as theirs lie inside
        // it; a leaf child itself) are tested together from one node's memory, halving the chain
        // of dependent steps of a descent. The ray goes on into the nearest it meets without a
        // round trip through the stack; the others it meets are pushed, farthest first, written
        // unconditionally and kept by advancing sp (which subtree a ray enters is a coin toss for
        // the branch predictor).
        const Bvh::WideNode& node = (*w.wide)[w.top.ref.first];
        float entry[4];
        const unsigned met = wide_entries(w.box_ray4, node, w.t_lo4, w.t_hi4, entry);
        if (met != 0 && (met & (met - 1)) == 0) {  // one subtree met: where the sort would put it
            const int k = std::countr_zero(met);
            w.top = {node.child[k], double{entry[k]}};
            return;
        }
        if (met != 0) {
            WalkEntry next[4];
            for (int k = 0; k < 4; ++k) next[k] = {node.child[k], (met >> k & 1) ? double{entry[k]} : inf};
            // Sorted by entry (a network of five compare-exchanges), nearest first.
            auto order = [&](int a, int b) {
                if (next[b].entry < next[a].entry) std::swap(next[a], next[b]);
            };
            order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);
            for (int k = 3; k >= 1; --k) {
                w.stack[w.sp] = next[k];
                w.sp += next[k].entry < inf ? 1 : 0;
            }
            w.top = next[0];
            return;
        }
    } else {
        leaf_candidates(ctx, w, w.top.ref, t_far, buf, undefined);
        w.t_hi4 = float_up(t_far + w.t_band);  // t_far changes in leaves only
    }
    // The next pending subtree the ray still meets within the range, t_far as it is now.
    w.have = false;
    while (w.sp > 0 && !w.have) {
        w.top = w.stack[--w.sp];
        w.have = w.top.entry <= t_far + w.t_band;
    }
}

void ReferenceScene::Impl::instance_candidates(const TraceContext& ctx, const RefInstance& inst,
                                               const scene::Ray& ray, double& t_far, RayBuffers& buf,
                                               bool& undefined) const {
    InstanceWalk w;
    begin_walk(ctx, inst, ray, t_far, buf, w);
    while (w.have) advance(ctx, w, t_far, buf, undefined);
}

void ReferenceScene::Impl::trace_ray_group(const TraceContext& ctx, const uint32_t* indices,
                                           ExpectedRay* outs, int count, TraceScratch& scratch) const {
    // What trace_ray does for each ray when the TLAS is one instance (its root a leaf of one):
    // the instance box test, the mask, the walk, the grouping and the acceptable hits.
    const RefInstance& inst = instances[0];
    const uint32_t cull_mask = ctx.args.cull_mask & cull_mask_mask;
    const bool visible = cull_mask != 0 && (raw_instances[inst.index].mask & cull_mask) != 0;
    struct Side {
        const scene::Ray* ray;
        RayBuffers buf;
        size_t first;
        double t_far;
        bool defined, undefined;
        InstanceWalk walk;  // walk.have: still walking
    };
    Side side[TraceScratch::group_size];  // (the walks are not cleared: begin_walk sets what they read)
    for (int k = 0; k < count; ++k) {
        Side& s = side[k];
        if (k == 0) {
            s.buf = {&scratch.candidates, &scratch.edge_info, &scratch.frame, &scratch.frame_valid};
        } else {
            TraceScratch::GroupRay& g = scratch.group[k - 1];
            g.candidates.clear();
            g.edge_info.clear();
            s.buf = {&g.candidates, &g.edge_info, &g.frame, &g.frame_valid};
        }
        s.ray = &ctx.batch->rays[indices[k]];
        s.first = s.buf.cands->size();
        s.t_far = s.ray->tmax;
        s.undefined = false;
        s.defined = begin_ray(ctx, indices[k], outs[k], s.first);
        s.walk.have = false;
        if (s.defined && visible && instance_box_met(world_ray(*s.ray), *s.ray, tlas.root_box, s.t_far))
            begin_walk(ctx, inst, *s.ray, s.t_far, s.buf, s.walk);
    }
    // In turn, a step each, until every walk has ended.
    for (bool any = true; any;) {
        any = false;
        for (int k = 0; k < count; ++k) {
            Side& s = side[k];
            if (!s.walk.have) continue;
            advance(ctx, s.walk, s.t_far, s.buf, s.undefined);
            any = true;
        }
    }
    for (int k = 0; k < count; ++k) {
        Side& s = side[k];
        if (!s.defined) continue;
        std::vector<Candidate>& cands = *s.buf.cands;
        if (cands.size() - s.first >= 2)
            watertight(inst.blas->geometries, s.first, s.first, cands, *s.buf.edge_info, scratch.watertight,
                       outs[k].watertight_t);
        finish_ray(ctx, *s.ray, outs[k], cands, s.first, s.t_far, s.undefined);
    }
    // Each ray's candidates after those of the rays before it.
    for (int k = 1; k < count; ++k) {
        const TraceScratch::GroupRay& g = scratch.group[k - 1];
        outs[k].first_candidate = static_cast<uint32_t>(scratch.candidates.size());
        scratch.candidates.insert(scratch.candidates.end(), g.candidates.begin(), g.candidates.end());
        scratch.edge_info.insert(scratch.edge_info.end(), g.edge_info.begin(), g.edge_info.end());
    }
}

}  // namespace asb::reference
