#include "probes/shader_variants.hpp"

#include <algorithm>

namespace asb::probes {

std::vector<std::string> ShaderSet::all() const {
    std::vector<std::string> out{raygen, miss, closest_hit};
    if (any_hit) out.push_back(*any_hit);
    if (intersection) out.push_back(*intersection);
    return out;
}

ProbeNeeds probe_needs(const model::Case& c, bool scene_has_aabbs, bool device_has_maintenance1) {
    ProbeNeeds n;
    const auto& probes = c.check.probes;
    auto wants = [&](model::ProbeSet p) {
        return std::find(probes.begin(), probes.end(), p) != probes.end();
    };
    n.builtins = wants(model::ProbeSet::builtins);
    n.log = wants(model::ProbeSet::any_hit_log);
    n.positions = wants(model::ProbeSet::positions);
    if (c.check.any_hit_log_capacity) n.log_capacity = *c.check.any_hit_log_capacity;
    n.cull_mask = n.builtins && device_has_maintenance1;
    for (const auto& b : c.ray_batches)
        if (model::any_ray_flags(b.per_ray, b.flags) & (model::ray_flag::skip_triangles | model::ray_flag::skip_aabbs))
            n.primitive_culling = true;
    for (const auto& h : c.sbt.hit_groups) {
        n.any_hit = n.any_hit || h.any_hit;
        n.intersection = n.intersection || (h.intersection && scene_has_aabbs);
    }
    return n;
}

ShaderSet shader_set(const ProbeNeeds& n) {
    std::string builtins = n.builtins ? ".builtins" : "";
    std::string cull = n.cull_mask ? ".cullmask" : "";
    std::string log = n.log ? ".log" : "";
    std::string positions = n.positions ? ".positions" : "";
    ShaderSet s;
    s.raygen = "probe.rgen" + builtins + (n.primitive_culling ? ".culling" : "");
    s.miss = "probe.rmiss" + builtins + cull;
    s.closest_hit = "probe.rchit" + builtins + cull + positions;
    if (n.any_hit) s.any_hit = "probe.rahit" + builtins + cull + log + positions;
    if (n.intersection) s.intersection = "probe.rint" + builtins + cull + log;
    return s;
}

}  // namespace asb::probes
