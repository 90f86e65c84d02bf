// Random valid cases for `asbench fuzz`, made from the case model's own types: triangle and AABB
// geometries in every vertex format, index type, stride, range offset and firstVertex, geometry
// transforms and flags, build flags, compaction, update and serialization steps, instances with
// every field (mirrored, near-singular and far-translated transforms, masks, SBT offsets, null
// BLAS), inactive (NaN) and degenerate primitives, ray flags, cull masks, SBT parameters, both
// APIs. Rays are aimed at the primitives the spec says the build holds, so most of them hit.
// The same seed gives the same case on every machine (scene/random.hpp: no std distributions).
#pragma once

#include <cstdint>

#include "model/case_model.hpp"

namespace asb::fuzz {

// Bounds and weights of the generator (probabilities in [0, 1]).
struct GenerateOptions {
    uint32_t max_geometries = 3;  // per case
    uint32_t max_primitives = 6;  // per geometry
    uint32_t max_blases = 2;
    uint32_t max_instances = 4;
    uint32_t max_batches = 2;
    uint32_t max_rays = 12;  // per batch
    double aabb_weight = 0.3;        // a geometry is AABBs rather than triangles
    double inactive_weight = 0.08;   // a primitive is inactive (NaN)
    double degenerate_weight = 0.05; // a triangle is degenerate (collinear or repeated vertex)
    double layout_weight = 0.35;     // each of: a vertex stride, a range offset, firstVertex, a count short of the data
    double transform_weight = 0.3;   // a triangle geometry has a geometry transform
    double odd_format_weight = 0.4;  // a triangle geometry has a vertex format other than R32G32B32
    double step_weight = 0.15;       // each of: compaction, serialization, an update step
    double ray_flag_weight = 0.3;    // a ray batch has ray flags
    double ray_query_weight = 0.5;   // the case is traced with ray queries too
};

// The case of one seed, named "fuzz.<seed>"; its description names the seed.
model::Case generate_case(uint64_t seed, const GenerateOptions& options = {});

}  // namespace asb::fuzz
