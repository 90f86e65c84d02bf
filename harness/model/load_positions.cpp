// The position-fetch probe set (check.probes "positions", VK_KHR_ray_tracing_position_fetch):
// the vertex positions of a hit may only be fetched from a BLAS built with ALLOW_DATA_ACCESS
// (VUID-HitTriangleVertexPositionsKHR-None-08751; the extension's description says the same of
// ray query), so a case that asks for them names the flag on every BLAS of triangles.
#include <algorithm>

#include "io/text_format.hpp"
#include "model/load_context.hpp"

namespace asb::model::load {

void check_positions(CaseBuilder& b) {
    const Case& c = b.result;
    if (std::find(c.check.probes.begin(), c.check.probes.end(), ProbeSet::positions) == c.check.probes.end()) return;
    for (std::size_t bi = 0; bi < c.blases.size() && bi < b.blas_origins.size(); ++bi) {
        const Blas& blas = c.blases[bi];
        const Origin& o = b.blas_origins[bi];
        if (!o.valid || o.source == nullptr || (blas.build_flags & build_flag::allow_data_access)) continue;
        const bool triangles = std::any_of(blas.geometries.begin(), blas.geometries.end(), [&](const std::string& n) {
            return std::any_of(c.geometries.begin(), c.geometries.end(), [&](const Geometry& g) {
                return g.name == n && std::holds_alternative<TriangleGeometry>(g.data);
            });
        });
        if (!triangles) continue;
        o.fail(b.saw_blases ? "/build_flags" : "",
               "check.probes asks for \"positions\", but BLAS " + io::quote_text(blas.name) +
                   " of triangles is not built with \"allow_data_access\" (position fetch reads only such "
                   "structures; add it to the BLAS's build_flags" +
                   std::string(b.saw_blases ? "" : ", in a \"blases\" entry") + ")");
    }
}

}  // namespace asb::model::load
