// 128-bit content digests (XXH3-128 from Debian's libxxhash: a maintained, fast, well-tested
// non-cryptographic hash; 128 bits so that a collision, which would silently serve another scene's
// cached oracle, is out of reach). The one hash of the project: content keys of scenes, batches and
// cached results, and the checksums of cache files.
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace asb::io {

struct Digest {
    uint64_t low = 0, high = 0;
    auto operator<=>(const Digest&) const = default;
    std::string hex() const;  // 32 lower-case hex digits, high word first
};

Digest digest_of(std::span<const std::byte> bytes);

// Streaming: every add() also hashes the length, so that field boundaries are unambiguous; words
// are taken little-endian, so the digest is the same on every machine.
class Digester {
  public:
    Digester();
    ~Digester();
    Digester(const Digester&) = delete;
    Digester& operator=(const Digester&) = delete;
    void add_bytes(std::span<const std::byte> bytes);
    void add_u64(uint64_t value);
    void add_u32(uint32_t value) { add_u64(value); }
    void add_f32(float value);
    void add_digest(const Digest& d);
    Digest finish() const;

  private:
    void raw(const void* data, size_t size);
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace asb::io
