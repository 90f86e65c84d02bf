// One ray's walk of one instance's BLAS: its set-up in object space, and its steps down the wide
// BVH, nearest subtree first, each leaf's candidates made as it is reached (candidates.cpp).
#include <bit>
#include <cstring>
#include <utility>

#include "reference/box_tests.hpp"
#include "reference/scene_impl.hpp"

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
    // Bound on T_pos for anything inside the BLAS: S <= |o| + 2 max|V| (|t d| <= |o| + max|V| inside).
    w.ray.pad = w.ray.k_eps_kappa * 2 * (w.ray.o_abs + rb.max_abs) + tiny;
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

void ReferenceScene::Impl::advance(const TraceContext& ctx, InstanceWalk& w, double& t_far, RayBuffers& buf,
                                   bool& undefined) const {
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

}  // namespace asb::reference
