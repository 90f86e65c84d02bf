// Stated expectations: what a case's author says a ray's outcome is, next to the ray or its batch
// ("expect" in cases/README.md). The comparator checks them in addition to the reference; a device
// result that agrees with the reference but not with the statement is an oracle disagreement (an
// error of the case or of the reference), never a driver failure. No JSON, no Vulkan.
#pragma once

#include <cstdint>
#include <map>
#include <optional>

namespace asb::model {

enum class ExpectedOutcome { hit, miss };

// The number of any-hit invocations of a ray: exact (only under NO_DUPLICATE_ANY_HIT_INVOCATION,
// or 0) or a lower bound.
struct AnyHitCount {
    uint32_t count = 0;
    bool at_least = false;

    bool operator==(const AnyHitCount&) const = default;
};

// Every field is optional: only what is stated is checked.
struct Expectation {
    std::optional<ExpectedOutcome> outcome;
    std::optional<float> t;
    std::optional<double> t_tolerance;  // absolute; default_t_tolerance(t) when not stated
    std::optional<uint32_t> instance;   // gl_InstanceID
    std::optional<uint32_t> custom_index;
    std::optional<uint32_t> geometry;
    std::optional<uint32_t> primitive;
    std::optional<uint32_t> hit_kind;  // 0..255; pipeline only: ray query has no hit kind
    std::optional<AnyHitCount> any_hit_count;
    std::optional<uint32_t> miss_index;  // the miss shader that ran
    // The committed hit attribute: barycentrics (u, v) of a triangle (u weighs V1, v V2), or what
    // the intersection shader reported; each alone, within barycentric_tolerance (default 1e-5).
    std::optional<float> barycentric_u, barycentric_v;
    std::optional<double> barycentric_tolerance;

    bool operator==(const Expectation&) const = default;
    bool empty() const { return *this == Expectation{}; }
};

// 1e-5 relative to max(1, |t|): far above fp32 rounding of a stated decimal, far below a
// different primitive's t in the ported scripts.
inline double default_t_tolerance(double t) {
    const double magnitude = t < 0 ? -t : t;
    return 1e-5 * (magnitude > 1 ? magnitude : 1);
}

// A batch's statements: one for every ray, and per ray (index in the batch), each field of which
// overrides the batch's.
struct BatchExpectations {
    std::optional<Expectation> every_ray;
    std::map<uint32_t, Expectation> rays;

    bool operator==(const BatchExpectations&) const = default;
    bool empty() const { return !every_ray && rays.empty(); }
    // The statement that holds for ray `index` (empty when none).
    Expectation for_ray(uint32_t index) const;
};

}  // namespace asb::model
