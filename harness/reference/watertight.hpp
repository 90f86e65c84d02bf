// The watertight grouping of the reference (R2.1, docs/oracle.md section T): the candidates of one
// ray and instance that are ambiguous only through the edge band, grouped into consistently
// oriented shared edges and closed fans, which the ray SHOULD hit at least one of. Internal to
// asb_reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "reference/decode.hpp"
#include "reference/reference.hpp"

namespace asb::reference {

// What a triangle candidate tells the grouping (its TraceScratch::edge_info byte): for a
// non-grazing triangle that is ambiguous only through the edge band (t clear of tmin and tmax),
// edge_info_near, the edges within T_pos (edge_info_edges: bit e for the edge opposite V_e) and
// whether n . d < 0 (edge_info_facing_negative); else 0.
inline constexpr uint8_t edge_info_edges = 7, edge_info_facing_negative = 8, edge_info_near = 16;

// The grouping's buffers, reused from ray to ray.
struct WatertightScratch {
    struct Near {
        size_t cand;
        const double* v;
        int near_edges;  // bit e: within T_pos of edge e (edge e is opposite vertex e)
        double sign;
    };
    struct FanEdge {
        const double* other;
        int dir;
    };
    std::vector<Near> near;
    std::vector<size_t> partners, fan;
    std::vector<FanEdge> edges;
};

// Groups the candidates [first, end) of one instance (whose BLAS's decoded geometries are
// `geometries`) into shared edges and closed fans, setting their watertight_group; group numbers
// are unique among the ray's candidates, which begin at ray_first. A group whose members are all
// confirmed and not dropped lowers watertight_t to the largest t + T_t among them.
void watertight(const std::vector<DecodedGeometry>& geometries, size_t ray_first, size_t first,
                std::vector<Candidate>& cands, const std::vector<uint8_t>& edge_info,
                WatertightScratch& scratch, double& watertight_t);

}  // namespace asb::reference
