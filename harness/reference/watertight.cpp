#include "reference/watertight.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <span>

namespace asb::reference {

namespace {

using Near = WatertightScratch::Near;
using FanEdge = WatertightScratch::FanEdge;

// Fans of more triangles than this are not checked for connectivity (nor grouped).
constexpr size_t max_fan = 1024;

bool same(const double* a, const double* b) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

// Which vertex of the triangle `v` is at `centre` (the last one there; 0 when none is).
int vertex_at(const double* v, const double* centre) {
    int ci = 0;
    for (int k = 0; k < 3; ++k)
        if (same(v + 3 * k, centre)) ci = k;
    return ci;
}

int near_edge_count(const Near& n) {
    return std::popcount(static_cast<unsigned>(n.near_edges));
}

// Numbers the groups of one ray and instance and records them in the candidates.
struct Groups {
    std::vector<Candidate>& cands;
    const std::vector<Near>& near;
    uint32_t next_group;
    double& watertight_t;

    bool grouped(size_t m) const { return cands[near[m].cand].watertight_group != 0; }
    void assign(std::span<const size_t> members) {
        const uint32_t group = next_group++;
        bool all_confirmed = true;
        double t_group = 0;
        for (size_t m : members) {
            Candidate& c = cands[near[m].cand];
            c.watertight_group = group;
            all_confirmed = all_confirmed && c.confirmed && c.dropped == DropReason::none;
            t_group = std::max(t_group, c.t + c.t_tol);
        }
        if (all_confirmed) watertight_t = std::min(watertight_t, t_group);
    }
};

// Shared edges: exactly one near edge in both triangles, the same two positions.
void group_shared_edges(Groups& groups, WatertightScratch& scratch) {
    const std::vector<Near>& near = groups.near;
    for (size_t a = 0; a < near.size(); ++a) {
        if (near_edge_count(near[a]) != 1 || groups.grouped(a)) continue;
        const int ea = std::countr_zero(static_cast<unsigned>(near[a].near_edges));
        const double* a0 = near[a].v + 3 * ((ea + 1) % 3);
        const double* a1 = near[a].v + 3 * ((ea + 2) % 3);
        std::vector<size_t>& partners = scratch.partners;
        partners.clear();
        for (size_t b = 0; b < near.size(); ++b) {
            if (b == a || near_edge_count(near[b]) != 1) continue;
            const int eb = std::countr_zero(static_cast<unsigned>(near[b].near_edges));
            const double* b0 = near[b].v + 3 * ((eb + 1) % 3);
            const double* b1 = near[b].v + 3 * ((eb + 2) % 3);
            if ((same(a0, b0) && same(a1, b1)) || (same(a0, b1) && same(a1, b0))) partners.push_back(b);
        }
        if (partners.size() != 1) continue;
        const size_t b = partners[0];
        // Consistent orientation: same winding seen from the ray, third vertices on opposite sides
        // (which, for a common edge and the same winding, means the edge is traversed in opposite order).
        if (near[a].sign != near[b].sign) continue;
        const int eb = std::countr_zero(static_cast<unsigned>(near[b].near_edges));
        const double* b0 = near[b].v + 3 * ((eb + 1) % 3);
        if (!same(a0, near[b].v + 3 * ((eb + 2) % 3)) || !same(a1, b0)) continue;
        groups.assign(std::array<size_t, 2>{a, b});
    }
}

// The fan's windings all agree with `sign`, none of its triangles is in a group yet, and every
// edge through the centre (given by its other endpoint) occurs exactly twice, once in each
// direction (consistent winding).
bool fan_consistent(const Groups& groups, std::span<const size_t> fan, const double* centre, double sign,
                    std::vector<FanEdge>& edges) {
    const std::vector<Near>& near = groups.near;
    edges.clear();
    bool ok = true;
    for (size_t m : fan) {
        if (near[m].sign != sign || groups.grouped(m)) ok = false;
        const int ci = vertex_at(near[m].v, centre);
        edges.push_back({near[m].v + 3 * ((ci + 1) % 3), +1});
        edges.push_back({near[m].v + 3 * ((ci + 2) % 3), -1});
    }
    if (!ok) return false;
    for (const FanEdge& e : edges) {
        int forward = 0, backward = 0;
        for (const FanEdge& o2 : edges)
            if (same(o2.other, e.other)) (o2.dir > 0 ? forward : backward)++;
        if (forward != 1 || backward != 1) ok = false;
    }
    return ok;
}

// Connectivity: the cycle walked from the fan's first triangle, each to the one whose edge
// through the centre follows its own, visits every triangle of the fan.
bool fan_closed(const std::vector<Near>& near, std::span<const size_t> fan, const double* centre) {
    uint64_t seen_bits[max_fan / 64] = {};
    if (fan.size() > max_fan) return false;
    size_t cur = 0, visited = 0;
    while (!(seen_bits[cur / 64] >> (cur % 64) & 1)) {
        seen_bits[cur / 64] |= uint64_t{1} << (cur % 64);
        ++visited;
        const int ci = vertex_at(near[fan[cur]].v, centre);
        const double* next_edge = near[fan[cur]].v + 3 * ((ci + 2) % 3);
        for (size_t m = 0; m < fan.size(); ++m) {
            const int cm = vertex_at(near[fan[m]].v, centre);
            if (same(near[fan[m]].v + 3 * ((cm + 1) % 3), next_edge)) cur = m;
        }
    }
    return visited == fan.size();
}

// Closed fans: triangles near two edges (so near the vertex between them) sharing that vertex.
void group_closed_fans(Groups& groups, WatertightScratch& scratch) {
    const std::vector<Near>& near = groups.near;
    for (size_t a = 0; a < near.size(); ++a) {
        if (near_edge_count(near[a]) != 2 || groups.grouped(a)) continue;
        // The edge that is not near is opposite the vertex.
        const int vertex = std::countr_zero(static_cast<unsigned>(~near[a].near_edges & edge_info_edges));
        const double* centre = near[a].v + 3 * vertex;
        std::vector<size_t>& fan = scratch.fan;
        fan.clear();
        for (size_t b = 0; b < near.size(); ++b) {
            for (int k = 0; k < 3; ++k)
                if (same(near[b].v + 3 * k, centre)) {
                    fan.push_back(b);
                    break;
                }
        }
        if (fan.size() < 3) continue;
        if (!fan_consistent(groups, fan, centre, near[a].sign, scratch.edges)) continue;
        if (!fan_closed(near, fan, centre)) continue;
        groups.assign(fan);
    }
}

}  // namespace

void watertight(const std::vector<DecodedGeometry>& geometries, size_t ray_first, size_t first,
                std::vector<Candidate>& cands, const std::vector<uint8_t>& edge_info,
                WatertightScratch& scratch, double& watertight_t) {
    // Triangles of this instance that are ambiguous only through the edge band.
    std::vector<Near>& near = scratch.near;
    near.clear();
    for (size_t k = first; k < cands.size(); ++k) {
        const uint8_t info = edge_info[k];
        if (!(info & edge_info_near)) continue;
        const Candidate& c = cands[k];
        const double* v = &geometries[c.geometry_index].data[size_t{c.primitive_id} * 9];
        near.push_back({k, v, info & edge_info_edges, info & edge_info_facing_negative ? -1.0 : 1.0});
    }
    if (near.size() < 2) return;
    uint32_t next_group = 1;
    for (size_t k = ray_first; k < first; ++k)
        next_group = std::max(next_group, cands[k].watertight_group + 1);
    Groups groups{cands, near, next_group, watertight_t};
    group_shared_edges(groups, scratch);
    group_closed_fans(groups, scratch);
}

}  // namespace asb::reference
