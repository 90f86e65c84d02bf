// The comparator: judges what the device probes wrote (probes/record.hpp) against the set of
// acceptable outcomes the reference computed (reference/reference.hpp), field by field, naming the
// rule of docs/oracle.md that each field answers to. No Vulkan, no JSON.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "compare/verdict.hpp"
#include "model/expectation.hpp"
#include "model/precision.hpp"
#include "probes/record.hpp"
#include "reference/positions.hpp"
#include "reference/reference.hpp"
#include "scene/scene.hpp"

namespace asb::compare {

// The label of a precision-class warning (docs/oracle.md, R2.4): a SHOULD, a failure when strict.
inline constexpr const char* rule_precision = "R2.4 precision";
// The label of a ray whose invocation log overflowed its capacity (check.any_hit_log_capacity):
// the log cannot show what it lost, so the ray is not judged complete, a failure of the case.
inline constexpr const char* rule_log_overflow = "any-hit log capacity";

struct CompareOptions {
    uint32_t max_mismatching_rays = 20;  // rays kept in full in BatchVerdict::first_mismatches
    std::optional<bool> strict;          // overrides the tolerance model's strict flag (SHOULD rules fail)
    // The batch's stated expectations (model/expectation.hpp), checked beside the reference on
    // the hit records; nullptr or empty: none.
    const model::BatchExpectations* stated = nullptr;
    // The stress series' precision class: fields it names are judged in ulps against its
    // thresholds, a SHOULD ("R2.4 precision", a warning; a failure when strict) in place of the
    // tolerance model's MUST check. nullptr or empty: none.
    const model::PrecisionThresholds* precision = nullptr;
    // The expected fetched positions of the traced state (reference/positions.hpp); needed when
    // the records hold positions (compare/positions.hpp, R9).
    const reference::ExpectedPositions* positions = nullptr;
};

// Judges every ray of `expected` (the checked sample) against the records. Empty record vectors
// (probe sets not run) are not judged. Rays with UNDEF inputs are counted, not judged.
BatchVerdict compare_batch(const reference::ExpectedBatch& expected, const scene::RayBatch& batch,
                           const probes::BatchRecords& records, const CompareOptions& options = {});

// The `reproduce` string of a ray: origin, direction, tmin, tmax (%.9g), flags, cull mask,
// SBT offset/stride, miss index and the batch name.
std::string reproduce_string(const scene::RayBatch& batch, uint32_t ray);

}  // namespace asb::compare
