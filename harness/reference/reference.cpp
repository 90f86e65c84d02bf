#include "reference/reference.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include "reference/box_tests.hpp"
#include "reference/bvh.hpp"
#include "reference/constants.hpp"
#include "reference/decode.hpp"
#include "reference/geometry.hpp"
#include "reference/memory.hpp"
#include "reference/parallel.hpp"
#include "reference/primitives.hpp"
#include "reference/scene_impl.hpp"
#include "reference/watertight.hpp"

namespace asb::reference {

namespace {

uint64_t splitmix(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// The rays a sample checks: the first `count` entries of a partial Fisher-Yates shuffle of 0..n-1
// (splitmix64 from `seed`), in increasing order. Only the displaced positions are stored, in a flat
// hash map, so the cost is O(count) rather than O(n).
std::vector<uint32_t> sample_rays(uint32_t n, uint32_t count, uint64_t seed) {
    struct Slot {
        uint32_t position = UINT32_MAX, value = 0;
    };
    size_t capacity = 16;
    while (capacity < 4 * size_t{count}) capacity *= 2;
    std::vector<Slot> displaced(capacity);
    auto slot_of = [&](uint32_t position) -> Slot& {
        size_t h = (position * 0x9E3779B97F4A7C15ull) >> 20;
        for (;; ++h) {
            Slot& s = displaced[h & (capacity - 1)];
            if (s.position == position || s.position == UINT32_MAX) return s;
        }
    };
    auto value_at = [&](uint32_t position) {
        const Slot& s = slot_of(position);
        return s.position == position ? s.value : position;
    };
    auto set = [&](uint32_t position, uint32_t value) {
        Slot& s = slot_of(position);
        s.position = position;
        s.value = value;
    };
    uint64_t state = seed;
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t j = i + static_cast<uint32_t>(splitmix(state) % (n - i));
        const uint32_t vi = value_at(i), vj = value_at(j);
        set(i, vj);
        set(j, vi);
    }
    // Increasing order through a bitmap of the chosen rays.
    std::vector<uint64_t> chosen((size_t{n} + 63) / 64);
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t v = value_at(i);
        chosen[v / 64] |= uint64_t{1} << (v % 64);
    }
    std::vector<uint32_t> out;
    out.reserve(count);
    for (size_t w = 0; w < chosen.size(); ++w)
        for (uint64_t bits = chosen[w]; bits != 0; bits &= bits - 1)
            out.push_back(static_cast<uint32_t>(w * 64 + std::countr_zero(bits)));
    return out;
}

bool finite_ray(const scene::Ray& r) {
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(r.origin[a]) || !std::isfinite(r.direction[a])) return false;
    if (std::isnan(r.tmin) || std::isnan(r.tmax) || r.tmin < 0 || r.tmax < r.tmin) return false;
    return r.direction[0] != 0 || r.direction[1] != 0 || r.direction[2] != 0;
}

}  // namespace

std::vector<uint32_t> acceptable(const ExpectedBatch& b, const ExpectedRay& r) {
    std::vector<uint32_t> out;
    out.reserve(r.acceptable_count);
    for (uint32_t k = r.first_candidate; k < r.first_candidate + r.candidate_count; ++k)
        if (b.candidates[k].acceptable) out.push_back(k);
    return out;
}

uint32_t hit_kind_bit(uint32_t hit_kind) {
    if (hit_kind == hit_kind_front_facing) return 1u << 8;
    if (hit_kind == hit_kind_back_facing) return 1u << 9;
    return hit_kind < 8 ? 1u << hit_kind : 0u;
}

const char* rule_of(DropReason r) {
    switch (r) {
        case DropReason::none:
            return "R5.5 closest hit";
        case DropReason::face_culled:
            return "R5.3 face culling";
        case DropReason::opacity_culled:
            return "R5.3 opacity culling";
        case DropReason::ignored:
            return "R5.4 any-hit ignore";
        case DropReason::no_intersection_shader:
            return "R4 intersection shader";
    }
    return "R5.5 closest hit";
}

ResolvedTolerances resolve(const model::Tolerances& t) {
    ResolvedTolerances r;
    r.strict = t.strict;
    r.k_pos = t.k_pos.value_or(t.strict ? k_pos_strict : k_pos_lenient);
    r.t_abs = t.t_abs.value_or(0.0);
    r.bary_abs = t.bary_abs.value_or(bary_floor);
    return r;
}
// The defaults of ResolvedTolerances are those of section T, as named here.
static_assert(ResolvedTolerances{}.k_pos == k_pos_lenient && ResolvedTolerances{}.bary_abs == bary_floor);

SceneState initial_state(const scene::Scene& s) {
    SceneState st;
    st.scene = &s;
    for (const auto& b : s.blases) st.blas_states.push_back(&b.built);
    st.instances = &s.tlas.instances;
    return st;
}

ObjectRay object_ray(const ExpectedInstance& inst, const scene::Ray& r) {
    ObjectRay out;
    double omag = 0, dmag = 0, tmag = 0;
    for (int i = 0; i < 3; ++i) {
        out.origin[i] = inst.w2o[4 * i + 3];
        out.direction[i] = 0;
        for (int c = 0; c < 3; ++c) {
            out.origin[i] += inst.w2o[4 * i + c] * r.origin[c];
            out.direction[i] += inst.w2o[4 * i + c] * r.direction[c];
        }
        omag = std::max(omag, std::abs(double{r.origin[i]}));
        dmag = std::max(dmag, std::abs(double{r.direction[i]}));
        tmag = std::max(tmag, std::abs(inst.o2w[4 * i + 3]));
    }
    const double scale = t_mat_scale * inst.kappa * inst.inv_norm;
    out.origin_tol = std::max(scale * (omag + tmag), t_mat_floor);
    out.direction_tol = std::max(scale * dmag, t_mat_floor);
    return out;
}

Obligation any_hit_obligation(const ExpectedRay& ray, const ExpectedBatch&, const Candidate& c,
                              double committed_t, bool terminated) {
    if (c.any_hit == AnyHitBehaviour::not_run || !c.exists) return Obligation::must_not;
    if (c.dropped == DropReason::face_culled || c.dropped == DropReason::opacity_culled ||
        c.dropped == DropReason::no_intersection_shader)
        return c.drop_certain ? Obligation::must_not : Obligation::may;
    if (!c.certain || terminated || ray.undefined) return Obligation::may;
    return c.t < committed_t - c.t_tol ? Obligation::must : Obligation::may;
}

bool intersection_required(const ExpectedRay& ray, const Candidate& c, double committed_t, bool terminated) {
    if (!c.is_aabb || c.box_touch != 1 || terminated || ray.undefined) return false;
    if (c.dropped == DropReason::no_intersection_shader || c.dropped == DropReason::opacity_culled)
        return false;
    return c.box_entry < committed_t - c.t_tol;
}

ReferenceScene::ReferenceScene(const SceneState& state) : impl_(std::make_unique<Impl>()) {
    rebuild(state);
}

void ReferenceScene::rebuild(const SceneState& state) {
    if (state.scene == nullptr || state.instances == nullptr)
        throw std::invalid_argument("reference: incomplete SceneState");
    Impl& im = *impl_;
    im.scene = state.scene;
    im.raw_instances = *state.instances;
    im.blases.resize(state.blas_states.size());
    for (size_t b = 0; b < state.blas_states.size(); ++b) {
        RefBlas& rb = im.blases[b];
        rb.max_abs = 0;
        for (int a = 0; a < 3; ++a) rb.lo[a] = inf, rb.hi[a] = -inf;
        if (state.blas_states[b] == nullptr) {
            rb.geometries.clear();
            rb.items.clear();
            rb.bvh.build({});
            continue;
        }
        decode_blas(*state.blas_states[b], rb.geometries);
        size_t primitives = 0;
        for (const auto& geo : rb.geometries) primitives += geo.primitive_count;
        std::vector<RefBlas::Item>& items = rb.input_items;
        items.clear();
        reserve_huge(items, primitives);
        for (uint32_t g = 0; g < rb.geometries.size(); ++g) {
            const auto& geo = rb.geometries[g];
            for (uint32_t j = 0; j < geo.primitive_count; ++j)
                if (geo.active[j] && !geo.degenerate[j]) items.push_back({g, j});
        }
        // Their boxes and the BLAS bounds, from the decoded geometries' (which hold those of the
        // active, non-degenerate primitives): every primitive of a single geometry is an item as
        // a rule, and then its boxes are the items' as they are.
        for (const auto& geo : rb.geometries) {
            rb.max_abs = std::max(rb.max_abs, geo.max_abs);
            for (int a = 0; a < 3; ++a)
                rb.lo[a] = std::min(rb.lo[a], geo.lo[a]), rb.hi[a] = std::max(rb.hi[a], geo.hi[a]);
        }
        std::span<const BoxF> boxes;
        if (rb.geometries.size() == 1 && items.size() == rb.geometries[0].primitive_count) {
            boxes = rb.geometries[0].boxes;
        } else {
            std::vector<BoxF>& gathered = rb.item_boxes;
            reserve_huge(gathered, items.size());
            gathered.resize(items.size());
            parallel_ranges(items.size(), 65536, [&](unsigned, size_t first, size_t last) {
                for (size_t i = first; i < last; ++i)
                    gathered[i] = rb.geometries[items[i].geometry].boxes[items[i].primitive];
            });
            boxes = gathered;
        }
        rb.bvh.build(boxes);
        reserve_huge(rb.items, items.size());
        rb.items.resize(items.size());
        parallel_ranges(items.size(), 65536, [&](unsigned, size_t first, size_t last) {
            for (size_t i = first; i < last; ++i) rb.items[i] = items[rb.bvh.items[i]];
        });
    }
    std::vector<BoxF> boxes;
    std::vector<RefInstance> instances;
    im.instances.clear();
    for (uint32_t i = 0; i < im.raw_instances.size(); ++i) {
        const auto& si = im.raw_instances[i];
        if (si.blas < 0 || static_cast<size_t>(si.blas) >= im.blases.size()) continue;
        const RefBlas& rb = im.blases[static_cast<size_t>(si.blas)];
        if (rb.empty()) continue;
        RefInstance ri;
        ri.index = i;
        ri.blas = &rb;
        for (int k = 0; k < 12; ++k) ri.m[k] = si.transform[k];
        const double* m = ri.m;
        const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9],
                     k = m[10];
        const double det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g);
        if (det == 0 || !std::isfinite(det)) continue;  // not invertible: invalid usage, never hit
        const double inv[9] = {(e * k - f * h) / det, (c * h - b * k) / det, (b * f - c * e) / det,
                               (f * g - d * k) / det, (a * k - c * g) / det, (c * d - a * f) / det,
                               (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
        std::memcpy(ri.inv, inv, sizeof inv);
        double norm = 0, inv_norm = 0;
        for (int r = 0; r < 3; ++r) {
            norm = std::max(norm, std::abs(m[4 * r]) + std::abs(m[4 * r + 1]) + std::abs(m[4 * r + 2]));
            inv_norm = std::max(inv_norm,
                                std::abs(inv[3 * r]) + std::abs(inv[3 * r + 1]) + std::abs(inv[3 * r + 2]));
            ri.inv_t[r] = -(inv[3 * r] * m[3] + inv[3 * r + 1] * m[7] + inv[3 * r + 2] * m[11]);
        }
        ri.kappa = norm * inv_norm;
        ri.inv_norm = inv_norm;
        // World bounds of the 8 transformed corners.
        double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
        for (int corner = 0; corner < 8; ++corner) {
            const double p[3] = {corner & 1 ? rb.hi[0] : rb.lo[0], corner & 2 ? rb.hi[1] : rb.lo[1],
                                 corner & 4 ? rb.hi[2] : rb.lo[2]};
            for (int r = 0; r < 3; ++r) {
                const double w = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
                lo[r] = std::min(lo[r], w);
                hi[r] = std::max(hi[r], w);
            }
        }
        boxes.push_back(outward_box(lo, hi));
        instances.push_back(ri);
    }
    im.tlas.build(boxes);
    im.instance_slot.assign(im.raw_instances.size(), -1);
    for (size_t i = 0; i < instances.size(); ++i) {
        im.instances.push_back(instances[im.tlas.items[i]]);
        im.instance_slot[im.instances.back().index] = static_cast<int32_t>(i);
    }
}

ReferenceScene::~ReferenceScene() = default;

uint64_t ReferenceScene::active_primitive_count() const {
    uint64_t n = 0;
    for (const auto& b : impl_->blases) n += b.items.size();
    return n;
}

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

bool ReferenceScene::Impl::begin_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out,
                                     size_t first) const {
    const scene::Ray& ray = ctx.batch->rays[index];
    out = ExpectedRay{};  // the result's storage is reused: every field is written here
    out.ray = index;
    out.miss_shader = ctx.batch->miss_index & miss_index_mask;
    out.first_candidate = static_cast<uint32_t>(first);
    out.watertight_t = inf;
    if (!finite_ray(ray) || out.miss_shader >= scene->sbt.miss_shaders) {
        out.undefined = 1;
        return false;
    }
    return true;
}

namespace {

// The TLAS walk's test of an instance box: met within a band that grows with the box's magnitude
// and the origin's, t_far as it is when the box is reached.
struct WorldRay {
    double o[3], inv_d[3];
    double world_pad;
};
WorldRay world_ray(const scene::Ray& ray) {
    WorldRay w;
    for (int a = 0; a < 3; ++a) w.o[a] = ray.origin[a], w.inv_d[a] = 1.0 / double{ray.direction[a]};
    w.world_pad = world_pad_relative * (max_abs3(w.o) + 1.0);
    return w;
}
bool instance_box_met(const WorldRay& w, const scene::Ray& ray, const BoxF& b, double t_far) {
    const double band = tlas_t_band_relative * (std::abs(t_far) + 1.0);
    const double pad = w.world_pad * (1 + max_abs3(b.lo) + max_abs3(b.hi));
    return box_entry(make_box_ray(w.o, w.inv_d, pad), b.lo, b.hi, ray.tmin - band, t_far + band) < inf;
}

}  // namespace

void ReferenceScene::Impl::trace_ray(const TraceContext& ctx, uint32_t index, ExpectedRay& out,
                                     TraceScratch& scratch) const {
    std::vector<Candidate>& cands = scratch.candidates;
    const size_t first = cands.size();
    if (!begin_ray(ctx, index, out, first)) return;
    const scene::Ray& ray = ctx.batch->rays[index];
    const uint32_t cull_mask = ctx.batch->cull_mask & cull_mask_mask;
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

void ReferenceScene::Impl::trace_ray_group(const TraceContext& ctx, const uint32_t* indices,
                                           ExpectedRay* outs, int count, TraceScratch& scratch) const {
    // What trace_ray does for each ray when the TLAS is one instance (its root a leaf of one):
    // the instance box test, the mask, the walk, the grouping and the acceptable hits.
    const RefInstance& inst = instances[0];
    const uint32_t cull_mask = ctx.batch->cull_mask & cull_mask_mask;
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
    const bool first_hit = ctx.batch->flags & model::ray_flag::terminate_on_first_hit;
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

ExpectedBatch ReferenceScene::trace(const scene::RayBatch& batch, const TraceOptions& options) const {
    ExpectedBatch out;
    trace(batch, options, out);
    return out;
}

void ReferenceScene::trace(const scene::RayBatch& batch, const TraceOptions& options,
                           ExpectedBatch& out) const {
    out.candidates.clear();
    out.instances.clear();
    out.blases.clear();
    out.content_key = 0;
    out.batch = batch.name;
    out.ray_count = batch.rays.size();
    out.flags = batch.flags;
    out.cull_mask = batch.cull_mask;
    out.pipeline_flags = batch.pipeline_flags;
    out.launch_width = batch.launch_width;
    out.launch_height = batch.launch_height;
    out.miss_shader_count = impl_->scene->sbt.miss_shaders;
    out.tolerances = resolve(options.tolerances);
    Impl::TraceContext ctx{};
    ctx.batch = &batch;
    ctx.tol = out.tolerances;
    ctx.skip_triangles = (batch.flags & model::ray_flag::skip_triangles) ||
                         (batch.pipeline_flags & model::pipeline_flag::skip_triangles);
    ctx.skip_aabbs = (batch.flags & model::ray_flag::skip_aabbs) ||
                     (batch.pipeline_flags & model::pipeline_flag::skip_aabbs);
    ctx.no_shrink = batch.flags & model::ray_flag::terminate_on_first_hit;
    for (const auto& hg : impl_->scene->sbt.hit_groups)
        if (hg.any_hit && hg.any_hit_action == model::AnyHitAction::terminate) ctx.no_shrink = true;

    // Instance table.
    for (uint32_t i = 0; i < impl_->raw_instances.size(); ++i) {
        const auto& si = impl_->raw_instances[i];
        ExpectedInstance ei;
        ei.active = si.blas >= 0;
        ei.visible = ei.active && (si.mask & batch.cull_mask & cull_mask_mask) != 0;
        ei.custom_index = si.custom_index & instance_custom_index_mask;
        ei.sbt_offset = si.sbt_offset & instance_sbt_offset_mask;
        ei.flags = si.flags & instance_flags_mask;
        ei.blas = si.blas;
        double max_m = 0;
        for (int k = 0; k < 12; ++k)
            ei.o2w[k] = si.transform[k], max_m = std::max(max_m, std::abs(ei.o2w[k]));
        ei.o2w_tol = 2 * max_m * eps32;
        if (const int32_t slot = impl_->instance_slot[i]; slot >= 0) {
            const RefInstance& ri = impl_->instances[static_cast<size_t>(slot)];
            ei.kappa = ri.kappa;
            ei.inv_norm = ri.inv_norm;
            double tmag = std::max({std::abs(ri.m[3]), std::abs(ri.m[7]), std::abs(ri.m[11])});
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) ei.w2o[4 * r + c] = ri.inv[3 * r + c];
                ei.w2o[4 * r + 3] = ri.inv_t[r];
            }
            const double scale = t_mat_scale * ri.kappa * ri.inv_norm;
            for (int k = 0; k < 12; ++k)
                ei.w2o_tol[k] = std::max(scale * (k % 4 == 3 ? tmag : 1.0), t_mat_floor);
        }
        out.instances.push_back(ei);
    }
    for (const auto& rb : impl_->blases) {
        ExpectedBlas eb;
        for (const auto& g : rb.geometries) {
            ExpectedGeometry eg;
            eg.is_aabb = g.is_aabb;
            eg.reachable = g.is_aabb ? !ctx.skip_aabbs : !ctx.skip_triangles;
            eg.primitive_count = g.primitive_count;
            for (uint32_t j = 0; j < g.primitive_count; ++j)
                if (!g.active[j]) eg.inactive.push_back(j);
            eb.geometries.push_back(std::move(eg));
        }
        out.blases.push_back(std::move(eb));
    }

    // The rays to check.
    const auto n = static_cast<uint32_t>(batch.rays.size());
    const bool sampled = options.sample && *options.sample < n;
    const std::vector<uint32_t> sample =
        sampled ? sample_rays(n, *options.sample, options.sample_seed) : std::vector<uint32_t>();
    const size_t checked = sampled ? sample.size() : n;
    // Workers take chunks of rays in turn; each chunk's candidates are appended in chunk order
    // (ordered_chunks), so the result does not depend on the thread count or timing, and
    // candidates are copied once, from a worker's reused buffer into the result.
    constexpr size_t chunk = 2048;
    const size_t chunks = (checked + chunk - 1) / chunk;
    unsigned threads = options.threads ? options.threads : default_thread_count();
    threads = static_cast<unsigned>(std::min<size_t>(threads, std::max<size_t>(chunks, 1)));
    reserve_huge(out.rays, checked);
    out.rays.resize(checked);  // kept elements are overwritten by trace_ray
    reserve_huge(out.candidates, checked + checked / 4);
    bool too_many = false;
    // A chunk's candidates go after those of the chunks before it (ordered_chunks commits them in
    // chunk order): its rays' first_candidate move by what is already there.
    auto append = [&](size_t c, const std::vector<Candidate>& list) {
        if (out.candidates.size() + list.size() > std::numeric_limits<uint32_t>::max()) too_many = true;
        const auto base = static_cast<uint32_t>(out.candidates.size());
        const size_t begin = c * chunk, end = std::min(checked, (c + 1) * chunk);
        for (size_t i = begin; i < end; ++i) out.rays[i].first_candidate += base;
        append_huge(out.candidates, list.data(), list.data() + list.size());
    };
    // With one instance, rays are traced in groups (trace_ray_group), each walk's steps filling the
    // others' waits; the results are trace_ray's.
    const bool groups = impl_->instances.size() == 1;
    auto trace_chunk = [&](TraceScratch& scratch, size_t c) -> const std::vector<Candidate>& {
        scratch.candidates.clear();
        scratch.edge_info.clear();
        const size_t begin = c * chunk, end = std::min(checked, (c + 1) * chunk);
        auto ray_index = [&](size_t i) { return sampled ? sample[i] : static_cast<uint32_t>(i); };
        if (groups)
            for (size_t i = begin; i < end; i += TraceScratch::group_size) {
                const int count = static_cast<int>(std::min<size_t>(TraceScratch::group_size, end - i));
                uint32_t indices[TraceScratch::group_size];
                for (int k = 0; k < count; ++k) indices[k] = ray_index(i + k);
                impl_->trace_ray_group(ctx, indices, &out.rays[i], count, scratch);
            }
        else
            for (size_t i = begin; i < end; ++i) impl_->trace_ray(ctx, ray_index(i), out.rays[i], scratch);
        return scratch.candidates;
    };
    ordered_chunks<TraceScratch>(chunks, threads, trace_chunk, append);
    if (too_many) throw std::length_error("reference: more than 2^32 candidates in one batch");
}

}  // namespace asb::reference
