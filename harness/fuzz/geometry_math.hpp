// Small geometry the fuzzer needs on the model's own values: transforms composed the way the case
// format composes them, and the primitives a geometry's build holds as the spec reads its range.
#pragma once

#include <vector>

#include "model/case_model.hpp"

namespace asb::fuzz {

// translate * Rz * Ry * Rx * scale (degrees), as the case format's transform object.
model::Matrix3x4 compose_transform(const model::Vec3& translate, const model::Vec3& degrees, const model::Vec3& scale);
model::Vec3 transform_point(const model::Matrix3x4& m, const model::Vec3& p);
// A unit vector from two numbers in [0, 1), uniform on the sphere.
model::Vec3 random_direction(double u, double v);

// The primitives the build holds (primitive_count of them, or all), each as points in the BLAS's
// space (the geometry transform applied): a triangle's three corners; a box's minimum, maximum
// and centre. An inactive primitive (NaN) has no points.
std::vector<std::vector<model::Vec3>> built_primitives(const model::Geometry& g);
// How many primitives the data holds (before primitive_count), and how many the build takes.
size_t primitives_in_data(const model::Geometry& g);
size_t primitives_built(const model::Geometry& g);

}  // namespace asb::fuzz
