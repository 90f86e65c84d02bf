#include "reference/bvh.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace asb::reference {

namespace {

float round_down(double x) {
    float f = static_cast<float>(x);
    if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return f;
}
float round_up(double x) {
    float f = static_cast<float>(x);
    if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}

// Spreads the low 10 bits of v so that bit i lands on bit 3i.
uint32_t spread_bits(uint32_t v) {
    v &= 0x3FFu;
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

// Stable LSD radix sort of (code << 32 | item) keys on their 30 code bits.
void sort_by_code(std::vector<uint64_t>& keys) {
    std::vector<uint64_t> other(keys.size());
    for (int shift = 32; shift < 62; shift += 10) {
        std::array<uint32_t, 1025> start{};
        for (uint64_t k : keys) ++start[((k >> shift) & 0x3FF) + 1];
        for (size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
        for (uint64_t k : keys) other[start[(k >> shift) & 0x3FF]++] = k;
        keys.swap(other);
    }
}

void grow(Bvh::Node& n, const BoxF& b) {
    for (int a = 0; a < 3; ++a) n.lo[a] = std::min(n.lo[a], b.lo[a]), n.hi[a] = std::max(n.hi[a], b.hi[a]);
}
void grow(Bvh::Node& n, const Bvh::Node& b) {
    for (int a = 0; a < 3; ++a) n.lo[a] = std::min(n.lo[a], b.lo[a]), n.hi[a] = std::max(n.hi[a], b.hi[a]);
}

}  // namespace

BoxF outward_box(const double lo[3], const double hi[3]) {
    BoxF b;
    for (int a = 0; a < 3; ++a) b.lo[a] = round_down(lo[a]), b.hi[a] = round_up(hi[a]);
    return b;
}

void Bvh::build(std::span<const BoxF> boxes) {
    const size_t n = boxes.size();
    nodes.clear();
    items.clear();
    if (n == 0) return;

    // Morton codes of the box centres over the bounds of the centres (10 bits per axis).
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const BoxF& b : boxes)
        for (int a = 0; a < 3; ++a) {
            const double c = 0.5 * (double{b.lo[a]} + double{b.hi[a]});
            clo[a] = std::min(clo[a], c), chi[a] = std::max(chi[a], c);
        }
    double scale[3];
    for (int a = 0; a < 3; ++a) scale[a] = chi[a] > clo[a] ? 1023.0 / (chi[a] - clo[a]) : 0.0;
    std::vector<uint64_t> keys(n);
    for (size_t i = 0; i < n; ++i) {
        uint32_t code = 0;
        for (int a = 0; a < 3; ++a) {
            const double c = 0.5 * (double{boxes[i].lo[a]} + double{boxes[i].hi[a]});
            const auto cell = static_cast<uint32_t>(std::clamp((c - clo[a]) * scale[a], 0.0, 1023.0));
            code |= spread_bits(cell) << (2 - a);
        }
        keys[i] = uint64_t{code} << 32 | i;
    }
    sort_by_code(keys);
    items.resize(n);
    for (size_t i = 0; i < n; ++i) items[i] = static_cast<uint32_t>(keys[i]);
    auto code_at = [&](uint32_t i) { return static_cast<uint32_t>(keys[i] >> 32); };

    // Top down, children allocated in pairs: a child always has a larger index than its parent.
    struct Range {
        uint32_t node, begin, end;
    };
    nodes.reserve(2 * (n / leaf_size + 1));
    nodes.push_back({});
    std::vector<Range> todo{{0, 0, static_cast<uint32_t>(n)}};
    while (!todo.empty()) {
        const Range r = todo.back();
        todo.pop_back();
        Node& node = nodes[r.node];
        const uint32_t count = r.end - r.begin;
        if (count <= leaf_size) {
            node.first = r.begin;
            node.count = count;
            continue;
        }
        const uint32_t first_code = code_at(r.begin), last_code = code_at(r.end - 1);
        uint32_t mid = r.begin + count / 2;  // equal codes: halves
        if (first_code != last_code) {
            // The first item with the highest differing bit set (codes are sorted).
            const uint32_t bit = 1u << (31 - std::countl_zero(first_code ^ last_code));
            uint32_t lo = r.begin, hi = r.end - 1;
            while (lo + 1 < hi) {
                const uint32_t m = lo + (hi - lo) / 2;
                ((code_at(m) & bit) ? hi : lo) = m;
            }
            mid = hi;
        }
        const auto left = static_cast<uint32_t>(nodes.size());
        node.first = left;
        node.count = 0;
        nodes.push_back({});
        nodes.push_back({});
        todo.push_back({left + 1, mid, r.end});
        todo.push_back({left, r.begin, mid});
    }
    // Bounds bottom up: children come after their parent.
    for (size_t k = nodes.size(); k-- > 0;) {
        Node& node = nodes[k];
        for (int a = 0; a < 3; ++a) node.lo[a] = INFINITY, node.hi[a] = -INFINITY;
        if (node.count == 0) {
            grow(node, nodes[node.first]);
            grow(node, nodes[node.first + 1]);
        } else {
            for (uint32_t i = node.first; i < node.first + node.count; ++i) grow(node, boxes[items[i]]);
        }
    }
}

}  // namespace asb::reference
