// Which compiled probe modules a case needs: derived from what it records and which
// stages its scene reaches, so nothing a case does not need is compiled or bound.
// Pure logic (no Vulkan), matching the variant names shaders/CMakeLists.txt produces.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "model/case_model.hpp"
#include "probes/record.hpp"

namespace asb::probes {

struct ProbeNeeds {
    bool builtins = false;           // record every built-in per stage
    bool log = false;                // any-hit / intersection invocation log
    bool cull_mask = false;          // read gl_CullMaskEXT (maintenance1 present and built-ins recorded)
    bool primitive_culling = false;  // some batch uses SkipTriangles / SkipAABBs ray flags
    bool any_hit = false;            // some hit group has an any-hit shader
    bool intersection = false;       // the scene has AABBs and some hit group has an intersection shader
    bool positions = false;          // fetched vertex positions (any-hit, closest-hit, ray query)
    uint32_t log_capacity = default_log_capacity;  // entries of each ray's log (check.any_hit_log_capacity)
};

struct ShaderSet {
    std::string raygen, miss, closest_hit;
    std::optional<std::string> any_hit, intersection;
    std::vector<std::string> all() const;
};

// `device_has_maintenance1`: gl_CullMaskEXT is read only where the device supports it.
ProbeNeeds probe_needs(const model::Case& c, bool scene_has_aabbs, bool device_has_maintenance1);
ShaderSet shader_set(const ProbeNeeds& needs);

}  // namespace asb::probes
