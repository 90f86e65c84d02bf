// What the comparator concludes, as plain data: per field and rule, per ray, per case.
// Consumed by the report and the baseline comparison. No Vulkan, no JSON.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace asb::compare {

enum class Severity { pass, warning, failure };

// One field of one ray that the comparator rejected (or warned about).
struct Mismatch {
    uint32_t ray = 0;
    std::string stage;     // "raygen", "closest_hit", ... or "record" for the hit record
    std::string field;     // "primitive_id", "t", ...
    std::string rule;      // the oracle rule, e.g. "R5.5 closest hit", "R2.1 watertightness"
    std::string expected;  // the expected set or value with its tolerance
    std::string observed;
    Severity severity = Severity::failure;
    std::string reproduce;  // the ray (origin, direction, tmin, tmax, flags, mask) and batch, verbatim
};

// Error statistics of a continuous field, over all rays that recorded it.
struct ErrorStats {
    uint64_t count = 0;
    double max_abs = 0, max_rel = 0, max_ulps = 0;
    double p50_ulps = 0, p90_ulps = 0, p99_ulps = 0;
};

struct BatchVerdict {
    std::string batch;
    uint64_t rays = 0;
    uint64_t rays_checked = 0;            // a seeded sample may be checked on perf cases
    uint64_t rays_ambiguous = 0;          // more than one acceptable outcome
    uint64_t rays_skipped_undefined = 0;  // UNDEF inputs, not judged
    uint64_t failures = 0;
    uint64_t warnings = 0;
    uint64_t watertight_violations = 0;  // misses and double hits on shared edges / closed fans
    uint64_t hits_expected = 0, hits_observed = 0;
    // Stated expectations (model/expectation.hpp): rays whose statement was checked, and fields
    // where the device agreed with the reference but not with the statement (an error of the case
    // or of the reference: rule "E2 oracle disagreement", counted here and not in failures).
    uint64_t statements_checked = 0;
    uint64_t oracle_disagreements = 0;
    uint64_t log_overflows = 0;  // rays whose invocation log overflowed (each also an "any-hit log capacity" failure)
    // Cases with a precision class (model/precision.hpp): the largest error in ulps of each class
    // judged ("t", "barycentrics", "object_ray", "matrices"), for the stress metrics. Not in results.json.
    std::map<std::string, double> precision_max_ulps;
    std::map<std::string, uint64_t> failures_by_rule;
    std::map<std::string, uint64_t> warnings_by_rule;
    std::map<std::string, ErrorStats> errors;  // by field name
    std::vector<Mismatch> first_mismatches;    // the first N, in ray order
};

}  // namespace asb::compare
