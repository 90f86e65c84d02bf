#include "io/digest.hpp"

#include <xxhash.h>

#include <bit>
#include <cstring>
#include <stdexcept>

#include "io/text_format.hpp"

namespace asb::io {

struct Digester::State {
    XXH3_state_t* xxh = nullptr;
};

std::string Digest::hex() const {
    return hex_digits(high, 16) + hex_digits(low, 16);
}

Digest digest_of(std::span<const std::byte> bytes) {
    const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
    return {h.low64, h.high64};
}

Digester::Digester() : state_(std::make_unique<State>()) {
    state_->xxh = XXH3_createState();
    if (!state_->xxh || XXH3_128bits_reset(state_->xxh) != XXH_OK) throw std::bad_alloc();
}

Digester::~Digester() {
    if (state_ && state_->xxh) XXH3_freeState(state_->xxh);
}

void Digester::raw(const void* data, size_t size) {
    XXH3_128bits_update(state_->xxh, data, size);
}

void Digester::add_u64(uint64_t value) {
    if constexpr (std::endian::native == std::endian::big) value = __builtin_bswap64(value);
    raw(&value, sizeof value);
}

void Digester::add_bytes(std::span<const std::byte> bytes) {
    add_u64(bytes.size());
    raw(bytes.data(), bytes.size());
}

void Digester::add_f32(float value) {
    add_u64(std::bit_cast<uint32_t>(value));
}

void Digester::add_digest(const Digest& d) {
    add_u64(d.low);
    add_u64(d.high);
}

Digest Digester::finish() const {
    const XXH128_hash_t h = XXH3_128bits_digest(state_->xxh);
    return {h.low64, h.high64};
}

}  // namespace asb::io
