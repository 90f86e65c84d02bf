// A stress series' precision class (docs/oracle.md, R2.4): per continuous field, the largest
// error in fp32 ulps that the series accepts before a `precision` warning. No JSON, no Vulkan.
#pragma once

#include <optional>
#include <string_view>

namespace asb::model {

// The continuous fields a precision class can cover, each a group of checked values:
//   t            hit t (record, HitT, logged any-hit t; triangles and procedural)
//   barycentrics the triangle hit attributes (ulps of 1: the attribute range)
//   object_ray   object ray origin and direction (ulps of the vector's largest component)
//   matrices     ObjectToWorld and WorldToObject, both layouts (ulps of the matrix's largest entry)
enum class PrecisionField { t, barycentrics, object_ray, matrices };

inline constexpr PrecisionField precision_fields[] = {PrecisionField::t, PrecisionField::barycentrics,
                                                      PrecisionField::object_ray, PrecisionField::matrices};

constexpr std::string_view to_string(PrecisionField f) {
    switch (f) {
        case PrecisionField::t:
            return "t";
        case PrecisionField::barycentrics:
            return "barycentrics";
        case PrecisionField::object_ray:
            return "object_ray";
        case PrecisionField::matrices:
            return "matrices";
    }
    return "?";
}

// Thresholds in ulps; a field left out keeps the tolerance model's MUST check.
struct PrecisionThresholds {
    std::optional<double> t, barycentrics, object_ray, matrices;

    const std::optional<double>& of(PrecisionField f) const {
        switch (f) {
            case PrecisionField::t:
                return t;
            case PrecisionField::barycentrics:
                return barycentrics;
            case PrecisionField::object_ray:
                return object_ray;
            case PrecisionField::matrices:
                break;
        }
        return matrices;
    }
    std::optional<double>& of(PrecisionField f) {
        return const_cast<std::optional<double>&>(static_cast<const PrecisionThresholds&>(*this).of(f));
    }
    bool empty() const { return !t && !barycentrics && !object_ray && !matrices; }
    bool operator==(const PrecisionThresholds&) const = default;
};

}  // namespace asb::model
