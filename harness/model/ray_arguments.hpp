// "per_ray" and "raw_arguments" of a ray batch: traceRayEXT arguments that differ per ray in one
// launch, and values with bits above their widths (model/spec_widths.hpp), which the device must
// ignore. No JSON, no Vulkan.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace asb::model {

// Each list given replaces the batch's value of its field. Ray i takes element i mod the list's
// size (cycled), or, with a seed, a reproducible choice of one element per ray and field.
struct PerRayArguments {
    std::vector<uint32_t> flags;  // ray_flag bits, one set per element
    std::vector<uint32_t> cull_mask;
    std::vector<uint32_t> sbt_offset;
    std::vector<uint32_t> sbt_stride;
    std::vector<uint32_t> miss_index;
    std::optional<uint64_t> seed;

    bool empty() const {
        return flags.empty() && cull_mask.empty() && sbt_offset.empty() && sbt_stride.empty() &&
               miss_index.empty();
    }
    bool operator==(const PerRayArguments&) const = default;
};

// The ray flags of every element of the list, together: what a batch's rays may set beside the
// batch's own flags (pass them in), for the features and probe variants that any of them needs.
inline uint32_t any_ray_flags(const PerRayArguments& p, uint32_t batch_flags) {
    for (const uint32_t f : p.flags) batch_flags |= f;
    return batch_flags;
}

}  // namespace asb::model
