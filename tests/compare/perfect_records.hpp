// Test helper: the BatchRecords a perfect driver would write for a batch, synthesized from the
// reference's own expected outcome (the closest acceptable candidate, or a miss).
#pragma once

#include <bit>
#include <cmath>
#include <limits>

#include "probes/record.hpp"
#include "reference/reference.hpp"
#include "scene/scene.hpp"

namespace asb::testing {

inline uint32_t first_hit_kind(uint32_t mask) {
    if (mask & reference::hit_kind_exact) return mask & 0xFFu;  // a custom report's kind
    const int bit = std::countr_zero(mask);
    if (bit == 8) return reference::hit_kind_front_facing;
    if (bit == 9) return reference::hit_kind_back_facing;
    return static_cast<uint32_t>(bit);
}

inline void fill_instance_builtins(probes::StageBuiltins& s, const reference::ExpectedBatch& e,
                                   const reference::Candidate& c, const scene::Ray& r) {
    const auto& inst = e.instances.at(c.instance_id);
    s.instance_id = c.instance_id;
    s.geometry_index = c.geometry_index;
    s.primitive_id = c.primitive_id;
    s.custom_index = inst.custom_index;
    const auto oray = reference::object_ray(inst, r);
    for (int a = 0; a < 3; ++a) {
        s.object_origin[a] = static_cast<float>(oray.origin[a]);
        s.object_direction[a] = static_cast<float>(oray.direction[a]);
    }
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 4; ++col) {
            s.object_to_world[col * 3 + row] = static_cast<float>(inst.o2w[4 * row + col]);
            s.world_to_object[col * 3 + row] = static_cast<float>(inst.w2o[4 * row + col]);
            s.object_to_world_3x4[row * 4 + col] = static_cast<float>(inst.o2w[4 * row + col]);
            s.world_to_object_3x4[row * 4 + col] = static_cast<float>(inst.w2o[4 * row + col]);
        }
}

inline void fill_ray_builtins(probes::StageBuiltins& s, const scene::RayBatch& b, uint32_t ray) {
    const scene::Ray& r = b.rays[ray];
    const uint32_t w = std::max(b.launch_width, 1u), h = std::max(b.launch_height, 1u);
    s.invocations = 1;
    s.launch_id[0] = ray % w, s.launch_id[1] = (ray / w) % h, s.launch_id[2] = ray / w / h;
    s.launch_size[0] = b.launch_width, s.launch_size[1] = b.launch_height, s.launch_size[2] = b.launch_depth;
    for (int a = 0; a < 3; ++a) s.world_origin[a] = r.origin[a], s.world_direction[a] = r.direction[a];
    s.tmin = r.tmin;
    const scene::RayArguments a = b.arguments(ray);
    s.incoming_flags = a.flags;
    s.cull_mask = a.cull_mask & 0xFF;
}

inline probes::BatchRecords perfect_records(const reference::ExpectedBatch& e, const scene::RayBatch& b,
                                            bool builtins = true, bool logs = true) {
    probes::BatchRecords rec;
    rec.hits.assign(b.rays.size(), probes::HitRecord{});
    if (builtins) rec.builtins.assign(b.rays.size(), probes::BuiltinsRecord{});
    if (logs) rec.logs.assign(b.rays.size(), probes::InvocationLog{});
    for (const auto& er : e.rays) {
        if (er.undefined) continue;
        const scene::Ray& r = b.rays[er.ray];
        probes::HitRecord& h = rec.hits[er.ray];
        const reference::Candidate* best = nullptr;
        for (uint32_t a : reference::acceptable(e, er)) {
            const auto& c = e.candidates[a];
            if (!best || (c.certain && !best->certain) || (c.certain == best->certain && c.t < best->t))
                best = &c;
        }
        if (builtins) {
            auto& rg = rec.builtins[er.ray].stage[static_cast<int>(probes::Stage::raygen)];
            fill_ray_builtins(rg, b, er.ray);
            rg.world_origin[0] = rg.world_direction[0] = rg.tmin = 0;  // raygen defines only the launch
            rg.world_origin[1] = rg.world_origin[2] = rg.world_direction[1] = rg.world_direction[2] = 0;
            rg.incoming_flags = rg.cull_mask = 0;
        }
        const double committed = best ? best->t : std::numeric_limits<double>::infinity();
        const bool terminated = best && ((b.arguments(er.ray).flags & model::ray_flag::terminate_on_first_hit) ||
                                         best->any_hit == reference::AnyHitBehaviour::terminate);
        if (best) {
            const bool chit = best->has_closest_hit && !(b.arguments(er.ray).flags & model::ray_flag::skip_closest_hit_shader);
            h.outcome = chit ? probes::outcome_closest_hit : probes::outcome_unwritten;
            h.closest_hit_invocations = chit ? 1 : 0;
            h.t = static_cast<float>(best->t);
            h.primitive_id = best->primitive_id;
            h.instance_id = best->instance_id;
            h.custom_index = e.instances[best->instance_id].custom_index;
            h.geometry_index = best->geometry_index;
            h.hit_kind = first_hit_kind(best->hit_kind_mask);
            h.hit_group = best->hit_group;
            h.barycentrics[0] = static_cast<float>(best->attr[0]);
            h.barycentrics[1] = static_cast<float>(best->attr[1]);
            if (builtins && chit) {
                auto& s = rec.builtins[er.ray].stage[static_cast<int>(probes::Stage::closest_hit)];
                fill_ray_builtins(s, b, er.ray);
                fill_instance_builtins(s, e, *best, r);
                s.hit_kind = h.hit_kind;
                s.hit_t = s.tmax = h.t;
                s.attributes[0] = h.barycentrics[0], s.attributes[1] = h.barycentrics[1];
            }
        } else {
            h.outcome = probes::outcome_miss;
            h.miss_invocations = 1;
            h.miss_shader = er.miss_shader;
            if (builtins) {
                auto& s = rec.builtins[er.ray].stage[static_cast<int>(probes::Stage::miss)];
                fill_ray_builtins(s, b, er.ray);
                s.tmax = r.tmax;
            }
        }
        // Any-hit and intersection invocations the oracle requires, plus the committed one's.
        auto log_entry = [&](uint32_t kind, const reference::Candidate& c, float t) {
            if (!logs) return;
            auto& log = rec.logs[er.ray];
            log.append(probes::LogEntry{kind << 24 | c.geometry_index, c.instance_id, c.primitive_id, t},
                       rec.log_capacity);
        };
        for (uint32_t k = 0; k < er.candidate_count; ++k) {
            const auto& c = e.candidates[er.first_candidate + k];
            const bool is_committed = &c == best;
            const bool isec =
                reference::intersection_required(er, c, committed, terminated) || (is_committed && c.is_aabb);
            if (isec) {
                ++h.intersection_invocations;
                log_entry(probes::log_kind_intersection, c, static_cast<float>(c.exists ? c.t : -1.0));
                if (builtins) {
                    auto& s = rec.builtins[er.ray].stage[static_cast<int>(probes::Stage::intersection)];
                    const uint32_t n = s.invocations;
                    fill_ray_builtins(s, b, er.ray);
                    s.invocations = n + 1;
                    fill_instance_builtins(s, e, c, r);
                    s.tmax = r.tmax;
                }
            }
            const bool any = reference::any_hit_obligation(er, e, c, committed, terminated) ==
                                 reference::Obligation::must ||
                             (is_committed && c.any_hit != reference::AnyHitBehaviour::not_run);
            if (any) {
                ++h.any_hit_invocations;
                h.last_any_hit_primitive = c.primitive_id;
                log_entry(probes::log_kind_any_hit, c, static_cast<float>(c.t));
                if (builtins) {
                    auto& s = rec.builtins[er.ray].stage[static_cast<int>(probes::Stage::any_hit)];
                    const uint32_t n = s.invocations;
                    fill_ray_builtins(s, b, er.ray);
                    s.invocations = n + 1;
                    fill_instance_builtins(s, e, c, r);
                    s.hit_kind = first_hit_kind(c.hit_kind_mask);
                    s.hit_t = s.tmax = static_cast<float>(c.t);
                    s.attributes[0] = static_cast<float>(c.attr[0]),
                    s.attributes[1] = static_cast<float>(c.attr[1]);
                }
            }
        }
    }
    return rec;
}

}  // namespace asb::testing
