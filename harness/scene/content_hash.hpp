// The content digests of a scene's parts (io::Digester: XXH3-128 over the exact bytes the
// device reads and every parameter), the same on every machine and every run.
#pragma once

#include "io/digest.hpp"

namespace asb::scene {

struct Blas;
struct RayBatch;

// Of the built state, every update state, build flags, compact and serialize.
io::Digest hash_blas(const Blas& blas);
// Of the rays, the launch size and every trace parameter (not the name).
io::Digest hash_ray_batch(const RayBatch& batch);

}  // namespace asb::scene
