// Per-ray traceRayEXT arguments (model::PerRayArguments): each ray's flags, cull mask, SBT offset
// and stride and miss index, as the distinct sets and each ray's index into them.
#include <array>
#include <map>

#include "scene/random.hpp"
#include "scene/scene.hpp"

namespace asb::scene {

void assign_ray_arguments(const model::RayBatch& model_batch, RayBatch& batch) {
    const model::PerRayArguments& p = model_batch.per_ray;
    batch.argument_sets.clear();
    batch.argument_of_ray.clear();
    if (p.empty()) return;
    // A seed chooses, per ray, one element of each given list in the order flags, cull_mask,
    // sbt_offset, sbt_stride, miss_index; without one, ray i takes element i mod the list's size.
    Random random(p.seed.value_or(0));
    auto pick = [&](const std::vector<uint32_t>& list, size_t ray, uint32_t& field) {
        if (list.empty()) return;
        field = list[p.seed ? random.below(list.size()) : ray % list.size()];
    };
    std::map<std::array<uint32_t, 5>, uint32_t> index_of;
    batch.argument_of_ray.reserve(batch.rays.size());
    for (size_t ray = 0; ray < batch.rays.size(); ++ray) {
        RayArguments a = batch.batch_arguments();
        pick(p.flags, ray, a.flags);
        pick(p.cull_mask, ray, a.cull_mask);
        pick(p.sbt_offset, ray, a.sbt_offset);
        pick(p.sbt_stride, ray, a.sbt_stride);
        pick(p.miss_index, ray, a.miss_index);
        const std::array<uint32_t, 5> key{a.flags, a.cull_mask, a.sbt_offset, a.sbt_stride, a.miss_index};
        auto [it, added] = index_of.emplace(key, static_cast<uint32_t>(batch.argument_sets.size()));
        if (added) batch.argument_sets.push_back(a);
        batch.argument_of_ray.push_back(it->second);
    }
}

}  // namespace asb::scene
