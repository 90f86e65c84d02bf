// What a case exercises, as items of the coverage matrix ("builtin:gl_HitTEXT@closest_hit",
// "ray_flag:cull_opaque", "api:compaction", ...), derived from the case and the probe variants
// it runs. The report shows item x case x verdict per device. No Vulkan.
#pragma once

#include <string>
#include <vector>

#include "model/case_model.hpp"
#include "probes/shader_variants.hpp"

namespace asb::runner {

std::vector<std::string> coverage_items(const model::Case& c, const probes::ProbeNeeds& needs,
                                        bool scene_has_aabbs);

}  // namespace asb::runner
