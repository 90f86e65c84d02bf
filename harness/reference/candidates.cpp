// The candidates of one BLAS leaf: each primitive's kind-specific test and fields
// (primitives.hpp), then the fields common to both kinds: identity, hit group (R5.6), opacity and
// its culling (R5.3), the any-hit shader (R5.4), confirmation.
#include <algorithm>
#include <cmath>
#include <optional>

#include "reference/aabb.hpp"
#include "reference/primitives.hpp"
#include "reference/scene_impl.hpp"
#include "reference/triangle.hpp"

namespace asb::reference {

namespace {

// The opacity of a primitive (R5.3): the geometry's OPAQUE flag, overridden by the instance's
// FORCE_OPAQUE / FORCE_NO_OPAQUE, which the ray's Opaque / NoOpaque override in turn.
bool final_opacity(uint32_t geometry_flags, uint32_t instance_flags, uint32_t ray_flags) {
    bool opaque = geometry_flags & model::geometry_flag::opaque;
    if (instance_flags & model::instance_flag::force_opaque) opaque = true;
    if (instance_flags & model::instance_flag::force_no_opaque) opaque = false;
    if (ray_flags & model::ray_flag::opaque) opaque = true;
    if (ray_flags & model::ray_flag::no_opaque) opaque = false;
    return opaque;
}

// R5.3: the ray's CullOpaque / CullNoOpaque flags drop a candidate of this (final) opacity.
bool opacity_culled(uint32_t ray_flags, bool opaque) {
    return ((ray_flags & model::ray_flag::cull_opaque) && opaque) ||
           ((ray_flags & model::ray_flag::cull_no_opaque) && !opaque);
}

// What the hit group's any-hit shader does with primitive j (R5.4): it does not run for an opaque
// primitive or without an any-hit shader.
AnyHitBehaviour any_hit_of(const model::HitGroup& hg, bool opaque, uint32_t j) {
    if (opaque || !hg.any_hit) return AnyHitBehaviour::not_run;
    switch (hg.any_hit_action) {
        case model::AnyHitAction::accept:
            return AnyHitBehaviour::accept;
        case model::AnyHitAction::ignore:
            return AnyHitBehaviour::ignore;
        case model::AnyHitAction::terminate:
            return AnyHitBehaviour::terminate;
        case model::AnyHitAction::ignore_even_primitives:
            return (j % 2 == 0) ? AnyHitBehaviour::ignore : AnyHitBehaviour::accept;
    }
    return AnyHitBehaviour::not_run;
}

// A custom report's any-hit behaviour: its after_any_hit, else the hit group's; none where the
// hit group's any-hit does not run.
AnyHitBehaviour report_any_hit(AnyHitBehaviour group, const model::ProceduralReport& report) {
    if (group == AnyHitBehaviour::not_run || !report.after_any_hit) return group;
    switch (*report.after_any_hit) {
        case model::AnyHitAction::ignore:
            return AnyHitBehaviour::ignore;
        case model::AnyHitAction::terminate:
            return AnyHitBehaviour::terminate;
        default:
            return AnyHitBehaviour::accept;
    }
}

uint32_t report_code(const model::ProceduralReport& report) {
    if (!report.after_any_hit) return 0;
    switch (*report.after_any_hit) {
        case model::AnyHitAction::ignore:
            return 2;
        case model::AnyHitAction::terminate:
            return 3;
        default:
            return 1;
    }
}

// A candidate with the fields that do not depend on its kind yet, its hit group (nullptr: past
// the table) and its opacity.
struct Started {
    Candidate c;
    const model::HitGroup* hg;
    bool opaque;
};

}  // namespace

void ReferenceScene::Impl::leaf_candidates(const TraceContext& ctx, const InstanceWalk& w, Bvh::Ref leaf,
                                           double& t_far, RayBuffers& buf, bool& undefined) const {
    const RefInstance& inst = *w.inst;
    const scene::Instance& si = raw_instances[inst.index];
    const RefBlas& rb = *inst.blas;
    const auto& sbt = scene->sbt;
    const scene::RayArguments& args = ctx.args;
    const uint32_t flags = args.flags;
    const PrimitiveRay& ray = w.ray;
    const uint32_t inst_flags = si.flags & instance_flags_mask;
    const Facing facing = facing_rules(flags, inst_flags);
    std::vector<Candidate>& cands = *buf.cands;
    std::vector<uint8_t>& edge_info = *buf.edge_info;
    auto start = [&](uint32_t g, uint32_t j, const DecodedGeometry& geo) {
        Started s;
        Candidate& c = s.c;
        c.instance_id = inst.index;
        c.geometry_index = g;
        c.primitive_id = j;
        c.is_aabb = geo.is_aabb;
        c.hit_group = (si.sbt_offset & instance_sbt_offset_mask) +
                      g * (args.sbt_stride & sbt_record_stride_mask) +
                      (args.sbt_offset & sbt_record_offset_mask);
        c.no_duplicate_any_hit = (geo.flags & model::geometry_flag::no_duplicate_any_hit) != 0;
        s.opaque = final_opacity(geo.flags, inst_flags, flags);
        s.hg = c.hit_group < sbt.hit_groups.size() ? &sbt.hit_groups[c.hit_group] : nullptr;
        return s;
    };
    // The steps common to both kinds once a kind has written its fields; then the candidate (and
    // a sphere's second report) joins the ray's, and a certain confirmed hit shrinks t_far.
    auto add = [&](Started& s, const std::optional<Candidate>& second_root, uint8_t near_info, uint32_t j) {
        Candidate& c = s.c;
        // R5.3 applies CullOpaque and CullNoOpaque to triangles and AABBs alike; a candidate
        // that is already dropped keeps its first reason.
        if (c.dropped == DropReason::none && opacity_culled(flags, s.opaque))
            c.dropped = DropReason::opacity_culled;
        if (s.hg == nullptr) {
            undefined = true;
            return;
        }
        c.has_closest_hit = s.hg->closest_hit;
        c.any_hit = any_hit_of(*s.hg, s.opaque, j);
        c.confirmed = c.exists && c.any_hit != AnyHitBehaviour::ignore;
        if (c.exists && c.dropped == DropReason::none && c.any_hit == AnyHitBehaviour::ignore)
            c.dropped = DropReason::ignored;
        if (second_root) {
            Candidate alt = *second_root;
            alt.has_closest_hit = c.has_closest_hit;
            alt.any_hit = c.any_hit;
            alt.dropped = c.dropped;
            alt.confirmed = c.confirmed;
            cands.push_back(alt);
            edge_info.push_back(0);
        }
        if (!ctx.no_shrink && c.certain && c.confirmed && c.dropped == DropReason::none) {
            const double cap =
                t_cos_floor_inverse * ray.pad / ray.f->d_len + t_relative * std::abs(c.t) + ctx.tol.t_abs;
            t_far = std::min(t_far, c.t + 2 * std::max(c.t_tol, cap));
        }
        cands.push_back(c);
        edge_info.push_back(near_info);
    };
    // A custom report primitive (reference.hpp, "reports"): one candidate per report that may be a
    // hit, in order, until one ends the intersection shader; the first carries the intersection
    // obligation, and with no report that may be a hit that obligation alone is listed.
    auto add_reports = [&](Started& s, const std::vector<model::ProceduralReport>& list, uint32_t j) {
        const Candidate base = s.c;
        const bool culled = opacity_culled(flags, s.opaque);
        const AnyHitBehaviour group = any_hit_of(*s.hg, s.opaque, j);
        double current = ray.tmax0;  // no report above an accepted one is a hit
        bool first = true;
        for (uint32_t k = 0; k < list.size(); ++k) {
            const model::ProceduralReport& report = list[k];
            const double t = report.t;
            if (!(t >= ray.tmin && t <= current)) continue;
            Candidate c = base;
            c.exists = 1;
            // Certain when the intersection shader certainly runs and t < the current tmax: a
            // report at t = tmax may be committed or dropped (R1.3).
            c.certain = base.box_touch == 1 && t < current;
            c.t = t;
            c.t_tol = ctx.tol.t_abs;
            c.hit_kind_mask = hit_kind_exact | report.hit_kind;
            c.attr[0] = k;
            c.attr[1] = 8 + report_code(report);
            c.attr_tol = 0;
            c.has_closest_hit = s.hg->closest_hit;
            c.any_hit = report_any_hit(group, report);
            c.confirmed = c.any_hit != AnyHitBehaviour::ignore;
            c.dropped = culled ? DropReason::opacity_culled
                               : (c.confirmed ? DropReason::none : DropReason::ignored);
            if (!first) c.box_touch = 0;
            first = false;
            if (!ctx.no_shrink && c.certain && c.confirmed && c.dropped == DropReason::none)
                t_far = std::min(t_far, c.t + 2 * std::max(c.t_tol, ctx.tol.t_abs) + t_relative * std::abs(c.t));
            cands.push_back(c);
            edge_info.push_back(0);
            if (!c.confirmed || culled) continue;
            current = t;
            if (c.any_hit == AnyHitBehaviour::terminate || (flags & model::ray_flag::terminate_on_first_hit)) break;
        }
        if (first) {
            Candidate c = base;
            if (c.dropped == DropReason::none && culled) c.dropped = DropReason::opacity_culled;
            c.has_closest_hit = s.hg->closest_hit;
            c.any_hit = group;
            cands.push_back(c);
            edge_info.push_back(0);
        }
    };
    for (uint32_t i = leaf.first; i < leaf.first + leaf.count; ++i) {
        const uint32_t g = rb.items[i].geometry, j = rb.items[i].primitive;
        const DecodedGeometry& geo = rb.geometries[g];
        if (geo.is_aabb ? ctx.skip_aabbs : ctx.skip_triangles) continue;
        // Each kind's intersection and the tests that drop it run before a candidate is made.
        if (!geo.is_aabb) {
            TriangleTest tri;
            if (!test_triangle(ray, &geo.data[size_t{j} * 9], tri)) continue;
            Started s = start(g, j, geo);
            const uint8_t near_info = triangle_candidate(ray, tri, facing, s.c);
            add(s, std::nullopt, near_info, j);
        } else {
            const double* box = &geo.data[size_t{j} * 6];
            AabbTouch touch;
            if (!touch_aabb(ray, box, touch)) continue;
            Started s = start(g, j, geo);
            const bool intersection_shader = s.hg != nullptr && s.hg->intersection;
            const std::optional<Candidate> second_root =
                aabb_candidate(ray, touch, box, geo.shape, intersection_shader, s.c);
            if (geo.shape == model::AabbShape::reports && intersection_shader) {
                static const std::vector<model::ProceduralReport> none;
                add_reports(s, geo.reports.empty() ? none : geo.reports[geo.reports.size() == 1 ? 0 : j], j);
                continue;
            }
            add(s, second_root, 0, j);
        }
    }
}

}  // namespace asb::reference
