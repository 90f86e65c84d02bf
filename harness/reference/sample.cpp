#include "reference/sample.hpp"

#include <bit>
#include <cstddef>

namespace asb::reference {

namespace {

// 2^64 divided by the golden ratio: splitmix64's increment, and the multiplier of Fibonacci
// hashing (consecutive positions spread over the table).
constexpr uint64_t golden_gamma = 0x9E3779B97F4A7C15ull;

// splitmix64 (its published constants).
uint64_t splitmix(uint64_t& state) {
    uint64_t z = (state += golden_gamma);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

}  // namespace

std::vector<uint32_t> sample_rays(uint32_t n, uint32_t count, uint64_t seed) {
    struct Slot {
        uint32_t position = UINT32_MAX, value = 0;
    };
    size_t capacity = 16;
    while (capacity < 4 * size_t{count}) capacity *= 2;
    std::vector<Slot> displaced(capacity);
    auto slot_of = [&](uint32_t position) -> Slot& {
        size_t h = (position * golden_gamma) >> 20;
        for (;; ++h) {
            Slot& s = displaced[h & (capacity - 1)];
            if (s.position == position || s.position == UINT32_MAX) return s;
        }
    };
    auto value_at = [&](uint32_t position) {
        const Slot& s = slot_of(position);
        return s.position == position ? s.value : position;
    };
    auto set = [&](uint32_t position, uint32_t value) {
        Slot& s = slot_of(position);
        s.position = position;
        s.value = value;
    };
    uint64_t state = seed;
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t j = i + static_cast<uint32_t>(splitmix(state) % (n - i));
        const uint32_t vi = value_at(i), vj = value_at(j);
        set(i, vj);
        set(j, vi);
    }
    // Increasing order through a bitmap of the chosen rays.
    std::vector<uint64_t> chosen((size_t{n} + 63) / 64);
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t v = value_at(i);
        chosen[v / 64] |= uint64_t{1} << (v % 64);
    }
    std::vector<uint32_t> out;
    out.reserve(count);
    for (size_t w = 0; w < chosen.size(); ++w)
        for (uint64_t bits = chosen[w]; bits != 0; bits &= bits - 1)
            out.push_back(static_cast<uint32_t>(w * 64 + std::countr_zero(bits)));
    return out;
}

}  // namespace asb::reference
