// The rules of reference.hpp that need no trace: hit kinds, rule names, tolerances, the object
// ray and the any-hit and intersection-shader obligations. The tracer is in the other files of
// asb_reference (scene_impl.hpp says which).
#include "reference/reference.hpp"

#include <algorithm>
#include <cmath>

#include "reference/constants.hpp"

namespace asb::reference {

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

}  // namespace asb::reference
