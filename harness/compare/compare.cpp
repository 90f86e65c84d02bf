#include "compare/compare.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <span>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "compare/positions.hpp"
#include "compare/stated.hpp"
#include "io/text_format.hpp"
#include "model/spec_widths.hpp"

namespace asb::compare {

namespace {

using reference::Candidate;
using reference::ExpectedBatch;
using reference::ExpectedRay;
using reference::Obligation;

constexpr double inf = std::numeric_limits<double>::infinity();
// probes::LogEntry::kind_and_geometry is kind << 24 | geometry index (shaders/record.glsl).
constexpr uint32_t log_kind_shift = 24;
constexpr uint32_t log_geometry_mask = (uint32_t{1} << log_kind_shift) - 1;

std::string fmt(const char* f, double a) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, a);
    return buf;
}
std::string num(double v) {
    return fmt("%.9g", v);
}
std::string hex(uint32_t v) {
    return "0x" + io::hex_digits(v);
}

bool same_bits(float a, float b) {
    return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
}

double ulps(double observed, double expected) {
    const float e = static_cast<float>(expected);
    float next = std::nextafter(std::abs(e), std::numeric_limits<float>::infinity());
    const double ulp = static_cast<double>(next) - std::abs(static_cast<double>(e));
    return std::abs(observed - expected) / (ulp > 0 ? ulp : std::numeric_limits<float>::denorm_min());
}

// |error| in fp32 ulps of `scale` (the field's magnitude; the ulp of 1 for a zero scale).
double ulps_of_scale(double error, double scale) {
    const float s = static_cast<float>(std::abs(scale) > 0 ? std::abs(scale) : 1.0);
    const double ulp = static_cast<double>(std::nextafter(s, std::numeric_limits<float>::infinity())) - s;
    return std::abs(error) / ulp;
}

double largest_magnitude(std::span<const double> values) {
    double m = 0;
    for (const double v : values) m = std::max(m, std::abs(v));
    return m;
}

std::string candidate_name(const Candidate& c) {
    return "(instance " + std::to_string(c.instance_id) + ", geometry " + std::to_string(c.geometry_index) +
           ", primitive " + std::to_string(c.primitive_id) + ", t " + num(c.t) + " +- " + num(c.t_tol) + ")";
}

struct Judge {
    const ExpectedBatch& ex;
    const scene::RayBatch& batch;
    const probes::BatchRecords& rec;
    const CompareOptions& opt;
    bool strict;
    BatchVerdict v;
    std::map<std::string, std::vector<double>> ulp_samples;
    uint32_t mismatching_rays = 0;
    // A batch's own arguments, for an expectation that lists no argument sets.
    reference::ExpectedArguments batch_arguments;

    // Per-ray state.
    const ExpectedRay* ray = nullptr;
    const reference::ExpectedArguments* args = nullptr;  // the ray's traceRayEXT arguments
    const Candidate* committed_candidate = nullptr;  // the matched committed hit of the hit record
    std::vector<Mismatch> ray_mismatches;
    bool ray_failed = false;

    void report(const std::string& stage, const std::string& field, const std::string& rule,
                const std::string& expected, const std::string& observed,
                Severity severity = Severity::failure) {
        Mismatch m;
        m.ray = ray->ray;
        m.stage = stage;
        m.field = field;
        m.rule = rule;
        m.expected = expected;
        m.observed = observed;
        m.severity = severity;
        if (severity == Severity::failure) {
            ++v.failures;
            ++v.failures_by_rule[rule];
            ray_failed = true;
        } else {
            ++v.warnings;
            ++v.warnings_by_rule[rule];
        }
        ray_mismatches.push_back(std::move(m));
    }
    void watertight_violation(const std::string& stage, const std::string& field, const std::string& expected,
                              const std::string& observed) {
        ++v.watertight_violations;
        report(stage, field, "R2.1 watertightness", expected, observed,
               strict ? Severity::failure : Severity::warning);
    }

    void stat(const std::string& field, double observed, double expected) {
        ErrorStats& s = v.errors[field];
        ++s.count;
        const double abs_err = std::abs(observed - expected);
        s.max_abs = std::max(s.max_abs, abs_err);
        if (expected != 0) s.max_rel = std::max(s.max_rel, abs_err / std::abs(expected));
        const double u = ulps(observed, expected);
        s.max_ulps = std::max(s.max_ulps, u);
        ulp_samples[field].push_back(u);
    }

    void check_value(const std::string& stage, const std::string& field, const std::string& rule,
                     double observed, double expected, double tol) {
        stat(field, observed, expected);
        if (!(std::abs(observed - expected) <= tol))
            report(stage, field, rule, num(expected) + " +- " + num(tol), num(observed));
    }

    // The precision class's threshold for `cls`, when the case's series has one.
    std::optional<double> precision_threshold(model::PrecisionField cls) const {
        if (opt.precision == nullptr) return std::nullopt;
        return opt.precision->of(cls);
    }

    // A continuous field of precision class `cls`: with a threshold, its error in ulps of `scale`
    // is a SHOULD (R2.4) in place of the tolerance's MUST; without one, check_value.
    void check_continuous(const std::string& stage, const std::string& field, const std::string& rule,
                          double observed, double expected, double tol, model::PrecisionField cls, double scale) {
        const auto threshold = precision_threshold(cls);
        if (!threshold) return check_value(stage, field, rule, observed, expected, tol);
        stat(field, observed, expected);
        const double u = std::isfinite(observed) ? ulps_of_scale(observed - expected, scale) : inf;
        double& largest = v.precision_max_ulps[std::string(model::to_string(cls))];
        largest = std::max(largest, u);
        if (!(u <= *threshold))
            report(stage, field, rule_precision,
                   num(expected) + " within " + num(*threshold) + " ulps of " + num(scale) + " (" + rule + ")",
                   num(observed) + " (" + fmt("%.4g", u) + " ulps)", should_severity());
    }
    void check_t(const std::string& stage, const std::string& field, const Candidate& c, double observed,
                 double tol) {
        check_continuous(stage, field, c.is_aabb ? "R4 procedural hitT" : "R1.2 hit t", observed, c.t, tol,
                         model::PrecisionField::t, c.t);
    }
    Severity should_severity() const { return strict ? Severity::failure : Severity::warning; }
    void check_exact(const std::string& stage, const std::string& field, const std::string& rule,
                     uint32_t observed, uint32_t expected) {
        if (observed != expected)
            report(stage, field, rule, std::to_string(expected), std::to_string(observed));
    }
    void check_bits(const std::string& stage, const std::string& field, const std::string& rule,
                    float observed, float expected) {
        if (!same_bits(observed, expected))
            report(stage, field, rule, num(expected) + " (bit-exact)", num(observed));
    }

    std::span<const Candidate> candidates() const {
        return {ex.candidates.data() + ray->first_candidate, ray->candidate_count};
    }

    // The acceptable candidate with these ids (closest t when several roots are listed).
    const Candidate* find_acceptable(uint32_t inst, uint32_t geo, uint32_t prim, double t) const {
        const Candidate* best = nullptr;
        for (const Candidate& c : candidates()) {
            if (!c.acceptable || c.instance_id != inst || c.geometry_index != geo || c.primitive_id != prim)
                continue;
            if (!best || std::abs(c.t - t) < std::abs(best->t - t)) best = &c;
        }
        return best;
    }
    const Candidate* find_candidate(uint32_t inst, uint32_t geo, uint32_t prim, double t) const {
        const Candidate* best = nullptr;
        for (const Candidate& c : candidates()) {
            if (c.instance_id != inst || c.geometry_index != geo || c.primitive_id != prim || !c.exists)
                continue;
            if (!best || std::abs(c.t - t) < std::abs(best->t - t)) best = &c;
        }
        return best;
    }

    std::string acceptable_text() const {
        std::string s = ray->miss_allowed ? "miss" : "";
        for (const Candidate& c : candidates()) {
            if (!c.acceptable) continue;
            if (!s.empty()) s += " | ";
            s += candidate_name(c);
            if (s.size() > 400) {
                s += " | ...";
                break;
            }
        }
        return s.empty() ? "nothing (no outcome)" : s;
    }

    // Why a hit on (inst, geo, prim) cannot be the committed one.
    std::string rule_for_unacceptable(uint32_t inst, uint32_t geo, uint32_t prim, double t) const {
        if (inst >= ex.instances.size()) return "R6 InstanceId range";
        const auto& ei = ex.instances[inst];
        if (!ei.active) return "R3 inactive instance";
        if (!reference::visible(ei, *args)) return "R3 instance mask";
        if (ei.blas >= 0 && static_cast<size_t>(ei.blas) < ex.blases.size()) {
            const auto& eb = ex.blases[static_cast<size_t>(ei.blas)];
            if (geo >= eb.geometries.size()) return "R6 GeometryIndex range";
            const auto& g = eb.geometries[geo];
            if (prim >= g.primitive_count) return "R6 PrimitiveId range";
            if (std::binary_search(g.inactive.begin(), g.inactive.end(), prim)) return "R3 inactive";
            if (!reference::reachable(g, *args)) return "R5.3 skip triangles/AABBs";
        }
        if (const Candidate* c = find_candidate(inst, geo, prim, t)) {
            if (c->dropped != reference::DropReason::none) return reference::rule_of(c->dropped);
        }
        return "R5.5 closest hit";
    }

    void check_instance_data(const std::string& stage, uint32_t inst_id, const probes::StageBuiltins& b,
                             const scene::Ray& r) {
        if (inst_id >= ex.instances.size()) return;
        const auto& ei = ex.instances[inst_id];
        check_exact(stage, "custom_index", "R6 InstanceCustomIndex", b.custom_index, ei.custom_index);
        const reference::ObjectRay oray = reference::object_ray(ei, r);
        using model::PrecisionField;
        const double origin_scale = largest_magnitude(oray.origin);
        const double direction_scale = largest_magnitude(oray.direction);
        for (int a = 0; a < 3; ++a) {
            check_continuous(stage, "object_origin", "R1.4 object ray", b.object_origin[a], oray.origin[a],
                             oray.origin_tol, PrecisionField::object_ray, origin_scale);
            check_continuous(stage, "object_direction", "R1.4 object ray", b.object_direction[a],
                             oray.direction[a], oray.direction_tol, PrecisionField::object_ray, direction_scale);
        }
        const double o2w_scale = largest_magnitude(ei.o2w), w2o_scale = largest_magnitude(ei.w2o);
        auto matrix = [&](const char* field, const char* rule, double observed, double expected, double tol,
                          double scale) {
            check_continuous(stage, field, rule, observed, expected, tol, PrecisionField::matrices, scale);
        };
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 4; ++col) {
                const double m = ei.o2w[4 * row + col], w = ei.w2o[4 * row + col],
                             wt = ei.w2o_tol[4 * row + col];
                matrix("object_to_world", "R1.4 ObjectToWorld", b.object_to_world[col * 3 + row], m, ei.o2w_tol,
                       o2w_scale);
                matrix("world_to_object", "R1.4 WorldToObject", b.world_to_object[col * 3 + row], w, wt, w2o_scale);
                matrix("object_to_world_3x4", "R1.4 ObjectToWorld3x4", b.object_to_world_3x4[row * 4 + col], m,
                       ei.o2w_tol, o2w_scale);
                matrix("world_to_object_3x4", "R1.4 WorldToObject3x4", b.world_to_object_3x4[row * 4 + col], w, wt,
                       w2o_scale);
            }
    }

    void check_ray_inputs(const std::string& stage, const probes::StageBuiltins& b, const scene::Ray& r) {
        for (int a = 0; a < 3; ++a) {
            check_bits(stage, "world_origin", "R1.4 WorldRayOrigin", b.world_origin[a], r.origin[a]);
            check_bits(stage, "world_direction", "R1.4 WorldRayDirection", b.world_direction[a],
                       r.direction[a]);
        }
        check_bits(stage, "tmin", "R6 RayTmin", b.tmin, r.tmin);
        check_exact(stage, "incoming_flags", "R6 IncomingRayFlags", b.incoming_flags, args->flags);
        // Where the probes did not read gl_CullMaskEXT (no maintenance1) the field stays 0.
        if (rec.cull_mask_recorded || b.cull_mask != 0) {
            check_exact(stage, "cull_mask", "R6 CullMask", b.cull_mask & model::cull_mask_mask,
                        args->cull_mask & model::cull_mask_mask);
            if ((b.cull_mask & ~model::cull_mask_mask) != 0)
                report(stage, "cull_mask", "R6 CullMask upper bits", "upper 24 bits zero (GLSL_EXT_ray_cull_mask)",
                       hex(b.cull_mask), Severity::warning);
        }
    }

    void check_launch(const std::string& stage, const probes::StageBuiltins& b) {
        const uint32_t w = std::max(batch.launch_width, 1u), h = std::max(batch.launch_height, 1u);
        const uint32_t id[3] = {ray->ray % w, (ray->ray / w) % h, ray->ray / w / h};
        const uint32_t size[3] = {batch.launch_width, batch.launch_height, batch.launch_depth};
        for (int a = 0; a < 3; ++a) {
            check_exact(stage, "launch_id", "R6 LaunchId", b.launch_id[a], id[a]);
            check_exact(stage, "launch_size", "R6 LaunchSize", b.launch_size[a], size[a]);
        }
    }

    void check_hit_attributes(const std::string& stage, const Candidate& c, const float attr[2]) {
        if (c.is_aabb) {
            check_value(stage, "attributes", "R4 hit attributes", attr[0], c.attr[0], c.attr_tol);
            check_value(stage, "attributes", "R4 hit attributes", attr[1], c.attr[1], c.attr_tol);
            return;
        }
        const std::string rule = "R2.5 barycentrics";
        constexpr auto cls = model::PrecisionField::barycentrics;
        check_continuous(stage, "barycentrics", rule, attr[0], c.attr[0], c.attr_tol, cls, 1);
        check_continuous(stage, "barycentrics", rule, attr[1], c.attr[1], c.attr_tol, cls, 1);
        // The range: within T_bary; with a class, within its threshold (ulps of 1) beyond the
        // reference's own value (a hit in the band outside an edge has u or v below 0).
        const auto threshold = precision_threshold(cls);
        if (!threshold) {
            const double tol = c.attr_tol;
            if (attr[0] < -tol || attr[1] < -tol || double{attr[0]} + attr[1] > 1 + tol)
                report(stage, "barycentrics", rule, "u, v >= -T_bary and u + v <= 1 + T_bary",
                       num(attr[0]) + ", " + num(attr[1]));
            return;
        }
        const double tol = *threshold * 0x1.0p-23;  // 2^-23: the fp32 ulp of 1
        if (attr[0] < std::min(0.0, c.attr[0]) - tol || attr[1] < std::min(0.0, c.attr[1]) - tol ||
            double{attr[0]} + attr[1] > std::max(1.0, c.attr[0] + c.attr[1]) + tol)
            report(stage, "barycentrics", rule_precision,
                   "u, v >= 0 and u + v <= 1 within " + num(*threshold) + " ulps of 1 (" + rule + ")",
                   num(attr[0]) + ", " + num(attr[1]), should_severity());
    }

    // Returns the committed t and whether the committed hit terminated the ray.
    std::pair<double, bool> check_hit_record(const scene::Ray& r) {
        const probes::HitRecord& h = rec.hits[ray->ray];
        const bool skip_chit = args->flags & model::ray_flag::skip_closest_hit_shader;
        const bool first_hit = args->flags & model::ray_flag::terminate_on_first_hit;
        double committed = inf;
        bool terminated = false;
        if (h.outcome == probes::outcome_closest_hit) {
            ++v.hits_observed;
            check_exact("record", "closest_hit_invocations", "R5.5 exactly one closest-hit or miss",
                        h.closest_hit_invocations, 1);
            check_exact("record", "miss_invocations", "R5.5 exactly one closest-hit or miss",
                        h.miss_invocations, 0);
            committed = h.t;
            const Candidate* c = find_acceptable(h.instance_id, h.geometry_index, h.primitive_id, h.t);
            if (c == nullptr) {
                report("closest_hit", "primitive",
                       rule_for_unacceptable(h.instance_id, h.geometry_index, h.primitive_id, h.t),
                       acceptable_text(),
                       "(instance " + std::to_string(h.instance_id) + ", geometry " +
                           std::to_string(h.geometry_index) + ", primitive " +
                           std::to_string(h.primitive_id) + ", t " + num(h.t) + ")");
                return {committed, first_hit};
            }
            terminated = first_hit || c->any_hit == reference::AnyHitBehaviour::terminate;
            committed_candidate = c;
            if (skip_chit)
                report("record", "outcome", "R5.5 SkipClosestHitShader", "no closest-hit", "closest-hit ran");
            if (!c->has_closest_hit)
                report("record", "outcome", "R5.5 closest-hit unused", "no closest-hit (hit group has none)",
                       "closest-hit ran");
            check_t("closest_hit", "t", *c, h.t, c->t_tol);
            if (h.instance_id < ex.instances.size())
                check_exact("closest_hit", "custom_index", "R6 InstanceCustomIndex", h.custom_index,
                            ex.instances[h.instance_id].custom_index);
            if (!reference::accepts_hit_kind(c->hit_kind_mask, h.hit_kind))
                report("closest_hit", "hit_kind", "R2.3 hit kind", "mask " + hex(c->hit_kind_mask),
                       hex(h.hit_kind));
            check_exact("closest_hit", "hit_group", "R5.6 SBT hit group", h.hit_group, c->hit_group);
            check_hit_attributes("closest_hit", *c, h.barycentrics);
            if (h.t > ray->watertight_t + 2 * c->t_tol && c->watertight_group == 0)
                watertight_violation(
                    "closest_hit", "t",
                    "a hit at t <= " + num(ray->watertight_t) + " (shared edge / closed fan)", num(h.t));
        } else if (h.outcome == probes::outcome_miss) {
            check_exact("record", "miss_invocations", "R5.5 exactly one closest-hit or miss",
                        h.miss_invocations, 1);
            check_exact("record", "closest_hit_invocations", "R5.5 exactly one closest-hit or miss",
                        h.closest_hit_invocations, 0);
            check_exact("miss", "miss_shader", "R5.6 SBT miss index", h.miss_shader, ray->miss_shader);
            if (!ray->miss_allowed)
                report("record", "outcome", "R5.5 miss", acceptable_text(), "miss");
            else if (ray->watertight_t < inf)
                watertight_violation(
                    "record", "outcome",
                    "a hit at t <= " + num(ray->watertight_t) + " (shared edge / closed fan)", "miss");
        } else if (h.outcome == probes::outcome_unwritten) {
            bool allowed = false;
            double t_low = inf;
            for (const Candidate& c : candidates()) {
                if (c.acceptable && (skip_chit || !c.has_closest_hit)) {
                    allowed = true;
                    t_low = std::min(t_low, c.t - c.t_tol);
                    if (c.any_hit == reference::AnyHitBehaviour::terminate) terminated = true;
                }
            }
            terminated = terminated || first_hit;
            committed = t_low;
            if (!allowed)
                report("record", "outcome", "R5.5 exactly one closest-hit or miss", acceptable_text(),
                       "neither closest-hit nor miss ran");
            check_exact("record", "closest_hit_invocations", "R5.5 exactly one closest-hit or miss",
                        h.closest_hit_invocations, 0);
            check_exact("record", "miss_invocations", "R5.5 exactly one closest-hit or miss",
                        h.miss_invocations, 0);
        } else {
            report("record", "outcome", "R5.5 exactly one closest-hit or miss", "1 (closest-hit) or 2 (miss)",
                   std::to_string(h.outcome));
        }
        // Invocation counts against the R5.4 / R4 obligations.
        uint32_t must_any_hit = 0, may_any_hit = 0, must_isec = 0;
        bool all_no_duplicate = true;
        for (const Candidate& c : candidates()) {
            const Obligation o = reference::any_hit_obligation(*ray, ex, c, committed, terminated);
            if (o == Obligation::must) ++must_any_hit;
            if (o != Obligation::must_not)
                ++may_any_hit, all_no_duplicate = all_no_duplicate && c.no_duplicate_any_hit;
            if (reference::intersection_required(*ray, c, committed, terminated)) ++must_isec;
        }
        (void)r;
        if (h.any_hit_invocations < must_any_hit)
            report("record", "any_hit_invocations", "R5.4 any-hit MUST", ">= " + std::to_string(must_any_hit),
                   std::to_string(h.any_hit_invocations));
        const bool complete = ray->candidates_complete_to >= r.tmax;
        if (complete && all_no_duplicate && h.any_hit_invocations > may_any_hit)
            report("record", "any_hit_invocations",
                   may_any_hit ? "R5.3 NO_DUPLICATE_ANY_HIT" : "R5.4 any-hit MUST NOT",
                   "<= " + std::to_string(may_any_hit), std::to_string(h.any_hit_invocations));
        if (h.intersection_invocations < must_isec)
            report("record", "intersection_invocations", "R4 intersection MUST",
                   ">= " + std::to_string(must_isec), std::to_string(h.intersection_invocations));
        return {committed, terminated};
    }

    void check_builtins(const scene::Ray& r) {
        const probes::BuiltinsRecord& br = rec.builtins[ray->ray];
        const auto& rg = br.stage[static_cast<int>(probes::Stage::raygen)];
        check_exact("raygen", "invocations", "R6 LaunchId", rg.invocations, 1);
        check_launch("raygen", rg);
        const auto& ms = br.stage[static_cast<int>(probes::Stage::miss)];
        if (ms.invocations > 0) {
            check_launch("miss", ms);
            check_ray_inputs("miss", ms, r);
            check_bits("miss", "tmax", "R6 miss RayTmax", ms.tmax, r.tmax);
            if (!ray->miss_allowed)
                report("miss", "invocations", "R5.5 miss", acceptable_text(), "miss shader ran");
        }
        const auto& ch = br.stage[static_cast<int>(probes::Stage::closest_hit)];
        if (ch.invocations > 0) {
            check_launch("closest_hit", ch);
            check_ray_inputs("closest_hit", ch, r);
            const Candidate* c =
                find_acceptable(ch.instance_id, ch.geometry_index, ch.primitive_id, ch.hit_t);
            if (!c) {
                report("closest_hit", "primitive",
                       rule_for_unacceptable(ch.instance_id, ch.geometry_index, ch.primitive_id, ch.hit_t),
                       acceptable_text(),
                       "(instance " + std::to_string(ch.instance_id) + ", geometry " +
                           std::to_string(ch.geometry_index) + ", primitive " +
                           std::to_string(ch.primitive_id) + ")");
            } else {
                check_t("closest_hit", "hit_t", *c, ch.hit_t, c->t_tol);
                check_bits("closest_hit", "tmax", "R6 RayTmax (alias of HitT)", ch.tmax, ch.hit_t);
                if (!reference::accepts_hit_kind(c->hit_kind_mask, ch.hit_kind))
                    report("closest_hit", "hit_kind", "R2.3 hit kind", "mask " + hex(c->hit_kind_mask),
                           hex(ch.hit_kind));
                check_hit_attributes("closest_hit", *c, ch.attributes);
                check_instance_data("closest_hit", ch.instance_id, ch, r);
            }
        }
        const auto& ah = br.stage[static_cast<int>(probes::Stage::any_hit)];
        if (ah.invocations > 0) {
            check_launch("any_hit", ah);
            check_ray_inputs("any_hit", ah, r);
            const Candidate* c = find_candidate(ah.instance_id, ah.geometry_index, ah.primitive_id, ah.hit_t);
            if (!c || c->any_hit == reference::AnyHitBehaviour::not_run) {
                if (!(ah.hit_t > ray->candidates_complete_to))
                    report("any_hit", "primitive", "R5.4 any-hit MUST NOT", "a listed non-opaque candidate",
                           "(instance " + std::to_string(ah.instance_id) + ", geometry " +
                               std::to_string(ah.geometry_index) + ", primitive " +
                               std::to_string(ah.primitive_id) + ", t " + num(ah.hit_t) + ")");
            } else {
                check_t("any_hit", "hit_t", *c, ah.hit_t, c->t_tol);
                check_bits("any_hit", "tmax", "R6 RayTmax (alias of HitT)", ah.tmax, ah.hit_t);
                if (!reference::accepts_hit_kind(c->hit_kind_mask, ah.hit_kind))
                    report("any_hit", "hit_kind", "R2.3 hit kind", "mask " + hex(c->hit_kind_mask),
                           hex(ah.hit_kind));
                check_hit_attributes("any_hit", *c, ah.attributes);
                check_instance_data("any_hit", ah.instance_id, ah, r);
            }
        }
        const auto& is = br.stage[static_cast<int>(probes::Stage::intersection)];
        if (is.invocations > 0) {
            check_launch("intersection", is);
            check_ray_inputs("intersection", is, r);
            check_intersection_target("intersection", is.instance_id, is.geometry_index, is.primitive_id);
            if (!(is.tmax >= r.tmin && is.tmax <= r.tmax))
                report("intersection", "tmax", "R6 RayTmax (intersection)",
                       "[" + num(r.tmin) + ", " + num(r.tmax) + "]", num(is.tmax));
            check_instance_data("intersection", is.instance_id, is, r);
        }
    }

    void check_intersection_target(const std::string& stage, uint32_t inst, uint32_t geo, uint32_t prim) {
        std::string why;
        if (inst >= ex.instances.size() || !reference::visible(ex.instances[inst], *args)) {
            why = "instance not visible";
        } else {
            const auto& ei = ex.instances[inst];
            const auto& eb = ex.blases.at(static_cast<size_t>(ei.blas));
            if (geo >= eb.geometries.size() || !eb.geometries[geo].is_aabb)
                why = "not an AABB geometry";
            else if (!reference::reachable(eb.geometries[geo], *args))
                why = "AABBs skipped";
            else if (prim >= eb.geometries[geo].primitive_count)
                why = "primitive out of range";
            else if (std::binary_search(eb.geometries[geo].inactive.begin(),
                                        eb.geometries[geo].inactive.end(), prim))
                why = "inactive AABB";
        }
        if (!why.empty())
            report(stage, "primitive", "R4 intersection MUST NOT", "an active, visible, reachable AABB",
                   "(instance " + std::to_string(inst) + ", geometry " + std::to_string(geo) +
                       ", primitive " + std::to_string(prim) + "): " + why);
    }

    void check_log(const scene::Ray& r, double committed, bool terminated) {
        const probes::InvocationLog& log = rec.logs[ray->ray];
        const auto n = static_cast<uint32_t>(log.entries.size());
        const bool overflow = log.count > rec.log_capacity || log.count > n;
        std::map<std::tuple<uint32_t, uint32_t, uint32_t>, uint32_t> any_hit_count;
        std::map<std::tuple<uint32_t, uint32_t, uint32_t>, bool> intersected;
        std::map<uint32_t, std::vector<uint32_t>> group_hits;  // watertight group -> primitives with any-hit
        for (uint32_t i = 0; i < n; ++i) {
            const probes::LogEntry& e = log.entries[i];
            const uint32_t kind = e.kind_and_geometry >> log_kind_shift;
            const uint32_t geo = e.kind_and_geometry & log_geometry_mask;
            const auto key = std::make_tuple(e.instance_id, geo, e.primitive_id);
            if (kind == probes::log_kind_any_hit) {
                ++any_hit_count[key];
                const Candidate* c = find_candidate(e.instance_id, geo, e.primitive_id, e.t);
                const Obligation o = c ? reference::any_hit_obligation(*ray, ex, *c, committed, terminated)
                                       : Obligation::must_not;
                if (o == Obligation::must_not) {
                    if (!c && e.t > ray->candidates_complete_to) continue;  // beyond the listed range: MAY
                    report("any_hit", "log", "R5.4 any-hit MUST NOT", "no any-hit for this candidate",
                           "(instance " + std::to_string(e.instance_id) + ", geometry " +
                               std::to_string(geo) + ", primitive " + std::to_string(e.primitive_id) +
                               ", t " + num(e.t) + ")");
                    continue;
                }
                check_t("any_hit", "log_t", *c, e.t, c->t_tol);
                if (c->watertight_group) {
                    auto& hits = group_hits[c->watertight_group];
                    if (std::find(hits.begin(), hits.end(), c->primitive_id + (c->geometry_index << 24)) ==
                        hits.end())
                        hits.push_back(c->primitive_id + (c->geometry_index << 24));
                }
            } else if (kind == probes::log_kind_intersection) {
                intersected[key] = true;
                check_intersection_target("intersection", e.instance_id, geo, e.primitive_id);
            } else {
                report("record", "log", "probe log kind", "1 (any-hit) or 2 (intersection)",
                       std::to_string(kind));
            }
        }
        for (const auto& [key, count] : any_hit_count) {
            const Candidate* c = find_candidate(std::get<0>(key), std::get<1>(key), std::get<2>(key), 0);
            // A custom report primitive has one candidate per report: one any-hit for each.
            uint32_t reports = 0;
            for (const Candidate& other : candidates())
                if (other.exists && std::make_tuple(other.instance_id, other.geometry_index, other.primitive_id) == key)
                    ++reports;
            const uint32_t allowed = std::max(reports, 1u);
            if (c && c->no_duplicate_any_hit && count > allowed)
                report("any_hit", "log", "R5.3 NO_DUPLICATE_ANY_HIT",
                       "at most " + std::to_string(allowed) + " any-hit(s) per primitive (one per report)",
                       std::to_string(count));
        }
        for (const auto& [group, prims] : group_hits)
            if (prims.size() > 1)
                watertight_violation("any_hit", "log", "one candidate per shared edge / closed fan",
                                     std::to_string(prims.size()) + " triangles of one group");
        if (overflow) {
            // What the log lost cannot be judged: said, never passed as if complete.
            ++v.log_overflows;
            report("record", "log", rule_log_overflow,
                   "at most " + std::to_string(rec.log_capacity) +
                       " any-hit and intersection invocations (check.any_hit_log_capacity)",
                   std::to_string(log.count) + " invocations, " + std::to_string(n) + " logged");
            return;
        }
        if (const Candidate* c = committed_candidate) {
            const auto key = std::make_tuple(c->instance_id, c->geometry_index, c->primitive_id);
            if (c->any_hit != reference::AnyHitBehaviour::not_run && !any_hit_count.count(key))
                report("any_hit", "log", "R5.4 any-hit MUST",
                       "an any-hit for the committed " + candidate_name(*c), "none logged");
            if (c->is_aabb && !intersected.count(key))
                report("intersection", "log", "R4 intersection MUST",
                       "an intersection for the committed " + candidate_name(*c), "none logged");
        }
        for (const Candidate& c : candidates()) {
            const auto key = std::make_tuple(c.instance_id, c.geometry_index, c.primitive_id);
            if (reference::any_hit_obligation(*ray, ex, c, committed, terminated) == Obligation::must &&
                !any_hit_count.count(key))
                report("any_hit", "log", "R5.4 any-hit MUST", "an any-hit for " + candidate_name(c),
                       "none logged");
            if (reference::intersection_required(*ray, c, committed, terminated) && !intersected.count(key))
                report("intersection", "log", "R4 intersection MUST",
                       "an intersection for " + candidate_name(c), "none logged");
        }
        (void)r;
    }

    // R9: the fetched positions (compare/positions.cpp).
    void check_position_record() {
        if (opt.positions == nullptr)
            throw std::logic_error("compare_batch: position records without the expected positions");
        std::vector<PositionFinding> findings;
        std::vector<PositionSample> samples;
        check_positions(ex, *opt.positions, rec.hits[ray->ray], rec.positions[ray->ray], findings, samples);
        for (const auto& s : samples) stat("positions", s.observed, s.expected);
        for (auto& f : findings) report(f.stage, f.field, f.rule, f.expected, f.observed);
    }

    void keep_mismatches() {
        if (ray_mismatches.empty() || mismatching_rays >= opt.max_mismatching_rays) return;
        ++mismatching_rays;
        const std::string repro = reproduce_string(batch, ray->ray);
        for (auto& m : ray_mismatches) {
            m.reproduce = repro;
            v.first_mismatches.push_back(std::move(m));
        }
    }

    // R6.3: a launch with a zero dimension has no work items, so no shader writes any record;
    // each stays as the tracer cleared it (zero bytes).
    void check_untouched() {
        auto zero = [](const auto& record) {
            const auto* p = reinterpret_cast<const unsigned char*>(&record);
            return std::all_of(p, p + sizeof record, [](unsigned char b) { return b == 0; });
        };
        auto check = [&](const char* what, bool written) {
            if (written) report("record", what, "R6 zero-sized launch", "untouched (all zero, as cleared)", "written");
        };
        const uint32_t i = ray->ray;
        check("hit_record", i < rec.hits.size() && !zero(rec.hits[i]));
        check("builtins", i < rec.builtins.size() && !zero(rec.builtins[i]));
        check("invocation_log", i < rec.logs.size() && (rec.logs[i].count != 0 || !rec.logs[i].entries.empty()));
        check("positions", i < rec.positions.size() && !zero(rec.positions[i]));
    }

    // The ray's stated expectation, after the reference's checks: a difference is the device's
    // failure when the reference also failed the ray, else an oracle disagreement.
    void check_statement() {
        if (!opt.stated || opt.stated->empty()) return;
        const model::Expectation e = opt.stated->for_ray(ray->ray);
        if (e.empty()) return;
        ++v.statements_checked;
        const bool skip_chit = args->flags & model::ray_flag::skip_closest_hit_shader;
        const bool reference_failed = ray_failed;
        for (const auto& d : stated_differences(e, rec.hits[ray->ray], skip_chit)) {
            if (reference_failed) {
                report("record", d.field, rule_stated_expectation, "stated " + d.expected, d.observed);
                continue;
            }
            Mismatch m;
            m.ray = ray->ray;
            m.stage = "record";
            m.field = d.field;
            m.rule = rule_oracle_disagreement;
            m.expected = "stated " + d.expected + "; the reference accepts the device's result";
            m.observed = d.observed;
            m.severity = Severity::failure;
            ++v.oracle_disagreements;
            ray_mismatches.push_back(std::move(m));
        }
    }

    void run() {
        v.batch = ex.batch;
        v.rays = ex.ray_count;
        for (const ExpectedRay& er : ex.rays) {
            ray = &er;
            args = er.arguments < ex.arguments.size() ? &ex.arguments[er.arguments] : &batch_arguments;
            committed_candidate = nullptr;
            ray_mismatches.clear();
            ray_failed = false;
            if (er.undefined) {
                ++v.rays_skipped_undefined;
                continue;
            }
            if (er.ray >= batch.rays.size()) continue;
            ++v.rays_checked;
            if (batch.zero_sized()) {
                check_untouched();
                keep_mismatches();
                continue;
            }
            if (er.acceptable_count + (er.miss_allowed ? 1u : 0u) > 1) ++v.rays_ambiguous;
            if (!er.miss_allowed) ++v.hits_expected;
            const scene::Ray& r = batch.rays[er.ray];
            double committed = -inf;
            bool terminated = true;
            if (er.ray < rec.hits.size()) std::tie(committed, terminated) = check_hit_record(r);
            if (er.ray < rec.builtins.size()) check_builtins(r);
            if (er.ray < rec.logs.size()) check_log(r, committed, terminated);
            if (er.ray < rec.positions.size() && er.ray < rec.hits.size()) check_position_record();
            if (er.ray < rec.hits.size()) check_statement();
            keep_mismatches();
        }
        for (auto& [field, samples] : ulp_samples) {
            ErrorStats& s = v.errors[field];
            auto pct = [&](double p) {
                const size_t k = std::min(samples.size() - 1,
                                          static_cast<size_t>(p * static_cast<double>(samples.size())));
                std::nth_element(samples.begin(), samples.begin() + static_cast<long>(k), samples.end());
                return samples[k];
            };
            s.p50_ulps = pct(0.5), s.p90_ulps = pct(0.9), s.p99_ulps = pct(0.99);
        }
    }
};

}  // namespace

std::string reproduce_string(const scene::RayBatch& batch, uint32_t ray) {
    const scene::Ray& r = batch.rays.at(ray);
    const scene::RayArguments a = batch.arguments(ray);
    char buf[512];
    std::snprintf(
        buf, sizeof buf,
        "batch=%s ray=%u origin=(%.9g, %.9g, %.9g) direction=(%.9g, %.9g, %.9g) tmin=%.9g tmax=%.9g "
        "flags=0x%x cull_mask=0x%x sbt_offset=%u sbt_stride=%u miss_index=%u pipeline_flags=0x%x",
        batch.name.c_str(), ray, r.origin[0], r.origin[1], r.origin[2], r.direction[0], r.direction[1],
        r.direction[2], r.tmin, r.tmax, a.flags, a.cull_mask, a.sbt_offset, a.sbt_stride, a.miss_index,
        batch.pipeline_flags);
    return buf;
}

BatchVerdict compare_batch(const reference::ExpectedBatch& expected, const scene::RayBatch& batch,
                           const probes::BatchRecords& records, const CompareOptions& options) {
    Judge j{expected, batch,   records, options, options.strict.value_or(expected.tolerances.strict),
            {},       {},      0,       {},      nullptr,
            nullptr,  nullptr, {},      false};
    const scene::RayArguments a = batch.batch_arguments();
    j.batch_arguments = {a.flags, a.cull_mask, a.sbt_offset, a.sbt_stride, a.miss_index,
                         (a.flags & model::ray_flag::skip_triangles) ||
                             (batch.pipeline_flags & model::pipeline_flag::skip_triangles),
                         (a.flags & model::ray_flag::skip_aabbs) ||
                             (batch.pipeline_flags & model::pipeline_flag::skip_aabbs)};
    j.run();
    return std::move(j.v);
}

}  // namespace asb::compare
