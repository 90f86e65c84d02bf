// The fetched positions of one ray (probes::PositionRecord) against the reference's vertices
// (reference/positions.hpp): docs/oracle.md R9. No Vulkan, no JSON.
#pragma once

#include <string>
#include <vector>

#include "probes/record.hpp"
#include "reference/positions.hpp"
#include "reference/reference.hpp"

namespace asb::compare {

inline constexpr const char* rule_fetched_positions = "R9.1 fetched positions";
inline constexpr const char* rule_fetch_coverage = "R9.2 position fetch coverage";

struct PositionFinding {
    std::string stage;  // "any_hit" (the candidate slot) or "closest_hit" (the committed slot)
    std::string field;  // "positions.count", "positions.primitive_id", "positions.v1.y", ...
    std::string rule;
    std::string expected, observed;
};

// One compared coordinate, for the error statistics.
struct PositionSample {
    double observed = 0, expected = 0;
};

// Judges both slots of `record` against the ray's hit record and the expected vertices; appends
// what it rejects to `findings` and every compared coordinate to `samples`.
void check_positions(const reference::ExpectedBatch& expected, const reference::ExpectedPositions& positions,
                     const probes::HitRecord& hit, const probes::PositionRecord& record,
                     std::vector<PositionFinding>& findings, std::vector<PositionSample>& samples);

}  // namespace asb::compare
