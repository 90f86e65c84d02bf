// A 64-bit content hash of our own (word-wise multiply-xorshift with a splitmix finaliser),
// independent of the standard library and byte-order-fixed (little-endian words), so the
// value is the same on every machine and every run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace asb::scene {

struct Blas;
struct RayBatch;

class ContentHasher {
  public:
    // Every call also hashes the length, so field boundaries are unambiguous.
    void add_bytes(std::span<const std::byte> bytes);
    void add_u64(uint64_t value);
    void add_u32(uint32_t value) { add_u64(value); }
    void add_f32(float value);
    uint64_t finish() const;

  private:
    void absorb(uint64_t word);
    uint64_t state_ = 0x243F6A8885A308D3ull;
    uint64_t words_ = 0;
};

// Of the built state, every update state, build flags, compact and serialize.
uint64_t hash_blas(const Blas& blas);
// Of the rays, the launch size and every trace parameter (not the name).
uint64_t hash_ray_batch(const RayBatch& batch);

}  // namespace asb::scene
