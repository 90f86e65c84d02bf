// Stated expectations (model/expectation.hpp) against what the device recorded: the fields of a
// ray's hit record that differ from its statement. The comparator (compare.cpp) classes each
// difference: with the reference satisfied it is an oracle disagreement (rule "E2"), an error of
// the case or of the reference; with the reference failed, a failure beside it ("E1"). No Vulkan.
#pragma once

#include <string>
#include <vector>

#include "model/expectation.hpp"
#include "probes/record.hpp"

namespace asb::compare {

inline constexpr const char* rule_stated_expectation = "E1 stated expectation";
inline constexpr const char* rule_oracle_disagreement = "E2 oracle disagreement";

struct StatedDifference {
    std::string field;  // "outcome", "t", "instance_id", ...
    std::string expected, observed;
};

// `skip_closest_hit`: the ray was traced with SkipClosestHitShader, so a hit leaves the record
// unwritten (a hit without its fields).
std::vector<StatedDifference> stated_differences(const model::Expectation& stated, const probes::HitRecord& h,
                                                 bool skip_closest_hit);

}  // namespace asb::compare
