#include "model/expectation.hpp"

namespace asb::model {

namespace {

template <class T>
void override_with(std::optional<T>& field, const std::optional<T>& value) {
    if (value) field = value;
}

}  // namespace

Expectation BatchExpectations::for_ray(uint32_t index) const {
    Expectation e = every_ray.value_or(Expectation{});
    auto it = rays.find(index);
    if (it == rays.end()) return e;
    const Expectation& r = it->second;
    override_with(e.outcome, r.outcome);
    override_with(e.t, r.t);
    override_with(e.t_tolerance, r.t_tolerance);
    override_with(e.instance, r.instance);
    override_with(e.custom_index, r.custom_index);
    override_with(e.geometry, r.geometry);
    override_with(e.primitive, r.primitive);
    override_with(e.hit_kind, r.hit_kind);
    override_with(e.any_hit_count, r.any_hit_count);
    override_with(e.miss_index, r.miss_index);
    override_with(e.barycentric_u, r.barycentric_u);
    override_with(e.barycentric_v, r.barycentric_v);
    override_with(e.barycentric_tolerance, r.barycentric_tolerance);
    // A ray stated to miss keeps none of the batch's hit fields (and the reverse).
    if (r.outcome == ExpectedOutcome::miss) {
        e.t.reset(), e.t_tolerance.reset(), e.instance.reset(), e.custom_index.reset(), e.geometry.reset();
        e.primitive.reset(), e.hit_kind.reset(), e.barycentric_u.reset(), e.barycentric_v.reset();
        e.barycentric_tolerance.reset();
    } else if (r.outcome == ExpectedOutcome::hit) {
        e.miss_index.reset();
    }
    return e;
}

}  // namespace asb::model
