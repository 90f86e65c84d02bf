#include "reference/bvh.hpp"
#include "reference/constants.hpp"
#include "reference/memory.hpp"
#include "reference/parallel.hpp"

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

// Morton codes: morton_axis_bits a cell coordinate on each axis, interleaved into 3 times as
// many bits, sorted in passes of radix_bits.
constexpr int morton_axis_bits = 10;
constexpr int morton_code_bits = 3 * morton_axis_bits;
constexpr double morton_max_cell = (1u << morton_axis_bits) - 1;  // cells 0 .. 1023 an axis
constexpr int radix_bits = 10;
constexpr size_t radix = size_t{1} << radix_bits;

// Spreads the low 10 bits of v so that bit i lands on bit 3i (the masks keep, at each step, the
// groups of bits the shift has moved into place).
uint32_t spread_bits(uint32_t v) {
    v &= low_bits(morton_axis_bits);
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

// Stable LSD radix sort of (code << 32 | item) keys on their 30 code bits; `other` is its buffer.
// Each pass counts and scatters contiguous ranges in parallel: a range's items of one digit go
// after those of the ranges before it, so the order is the sequential sort's.
void sort_by_code(std::vector<uint64_t>& keys, std::vector<uint64_t>& other) {
    constexpr size_t grain = grain_light;
    static_assert(morton_code_bits % radix_bits == 0, "whole passes over the code bits");
    reserve_huge(other, keys.size());
    other.resize(keys.size());
    std::vector<std::array<uint32_t, radix>> start(default_thread_count());
    for (int shift = 32; shift < 32 + morton_code_bits; shift += radix_bits) {
        const unsigned ranges =
            parallel_ranges(keys.size(), grain, [&](unsigned k, size_t first, size_t last) {
                start[k].fill(0);
                for (size_t i = first; i < last; ++i) ++start[k][(keys[i] >> shift) & (radix - 1)];
            });
        uint32_t total = 0;
        for (size_t digit = 0; digit < radix; ++digit)
            for (unsigned k = 0; k < ranges; ++k) {
                const uint32_t count = start[k][digit];
                start[k][digit] = total;
                total += count;
            }
        parallel_ranges(keys.size(), grain, [&](unsigned k, size_t first, size_t last) {
            std::array<uint32_t, radix>& next = start[k];
            for (size_t i = first; i < last; ++i) other[next[(keys[i] >> shift) & (radix - 1)]++] = keys[i];
        });
        keys.swap(other);
    }
}

void grow(BoxF& b, const float lo[3], const float hi[3]) {
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], lo[a]), b.hi[a] = std::max(b.hi[a], hi[a]);
}
constexpr BoxF empty_box{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};

// keys[i] = (Morton code of box i's centre over the bounds of the centres) << 32 | i.
void morton_keys(std::span<const BoxF> boxes, std::vector<uint64_t>& keys) {
    const size_t n = boxes.size();
    // (Minima and maxima are exact, so the ranges' bounds combine to the same bounds in any order.)
    struct CentreBounds {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    };
    std::vector<CentreBounds> range_bounds(default_thread_count());
    parallel_ranges(n, grain_light, [&](unsigned k, size_t first, size_t last) {
        CentreBounds cb;
        for (size_t i = first; i < last; ++i)
            for (int a = 0; a < 3; ++a) {
                const double c = 0.5 * (double{boxes[i].lo[a]} + double{boxes[i].hi[a]});
                cb.lo[a] = std::min(cb.lo[a], c), cb.hi[a] = std::max(cb.hi[a], c);
            }
        range_bounds[k] = cb;
    });
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const CentreBounds& cb : range_bounds)
        for (int a = 0; a < 3; ++a) clo[a] = std::min(clo[a], cb.lo[a]), chi[a] = std::max(chi[a], cb.hi[a]);
    double scale[3];
    for (int a = 0; a < 3; ++a) scale[a] = chi[a] > clo[a] ? morton_max_cell / (chi[a] - clo[a]) : 0.0;
    reserve_huge(keys, n);
    keys.resize(n);
    parallel_ranges(n, grain_heavy, [&](unsigned, size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
            uint32_t code = 0;
            for (int a = 0; a < 3; ++a) {
                const double c = 0.5 * (double{boxes[i].lo[a]} + double{boxes[i].hi[a]});
                const auto cell =
                    static_cast<uint32_t>(std::clamp((c - clo[a]) * scale[a], 0.0, morton_max_cell));
                code |= spread_bits(cell) << (2 - a);
            }
            keys[i] = uint64_t{code} << 32 | i;
        }
    });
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
    wide.clear();
    root = {};
    root_box = empty_box;
    if (n == 0) return;

    std::vector<uint64_t>& keys = keys_;
    morton_keys(boxes, keys);
    sort_by_code(keys, sort_buffer_);
    reserve_huge(items, n);
    items.resize(n);
    parallel_ranges(n, grain_light, [&](unsigned, size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) items[i] = static_cast<uint32_t>(keys[i]);
    });
    auto code_at = [&](uint32_t i) { return static_cast<uint32_t>(keys[i] >> 32); };

    // Top down: a range of more than leaf_size items becomes a node, its halves its children.
    root = {0, static_cast<uint32_t>(n)};
    if (n <= leaf_size) {
        for (uint32_t i = 0; i < n; ++i) grow(root_box, boxes[items[i]].lo, boxes[items[i]].hi);
        return;
    }
    auto split_point = [&](uint32_t begin, uint32_t end) {
        const uint32_t first_code = code_at(begin), last_code = code_at(end - 1);
        if (first_code == last_code) return begin + (end - begin) / 2;  // equal codes: halves
        // The first item with the highest differing bit set (codes are sorted).
        const uint32_t bit = 1u << (31 - std::countl_zero(first_code ^ last_code));
        uint32_t lo = begin, hi = end - 1;
        while (lo + 1 < hi) {
            const uint32_t m = lo + (hi - lo) / 2;
            ((code_at(m) & bit) ? hi : lo) = m;
        }
        return hi;
    };
    struct Range {
        uint32_t node, begin, end;
    };
    reserve_huge(nodes, n / 2 + 1);
    nodes.emplace_back();
    root = {0, 0};
    std::vector<Range> todo{{0, 0, static_cast<uint32_t>(n)}};
    while (!todo.empty()) {
        const Range r = todo.back();
        todo.pop_back();
        const uint32_t mid = split_point(r.begin, r.end);
        const uint32_t bounds[3] = {r.begin, mid, r.end};
        for (int k = 0; k < 2; ++k) {
            const uint32_t begin = bounds[k], count = bounds[k + 1] - bounds[k];
            if (count <= leaf_size) {
                nodes[r.node].child[k] = {begin, count};
                continue;
            }
            const auto child = static_cast<uint32_t>(nodes.size());
            nodes.emplace_back();
            nodes[r.node].child[k] = {child, 0};
            todo.push_back({child, begin, begin + count});
        }
    }
    fit_boxes(boxes);
    widen();
}

// The children's boxes of every node: those of leaf children in parallel, then bottom up
// (children come after their parent); and the root's box.
void Bvh::fit_boxes(std::span<const BoxF> boxes) {
    auto set_child_box = [](Node& node, int c, const BoxF& b) {
        for (int a = 0; a < 3; ++a) node.box[a][0][c] = b.lo[a], node.box[a][1][c] = b.hi[a];
    };
    auto child_box = [](const Node& node, int c) {
        BoxF b;
        for (int a = 0; a < 3; ++a) b.lo[a] = node.box[a][0][c], b.hi[a] = node.box[a][1][c];
        return b;
    };
    parallel_ranges(nodes.size(), grain_heavy, [&](unsigned, size_t first, size_t last) {
        for (size_t k = first; k < last; ++k)
            for (int c = 0; c < 2; ++c) {
                const Ref ref = nodes[k].child[c];
                if (ref.count == 0) continue;
                BoxF b = empty_box;
                for (uint32_t i = ref.first; i < ref.first + ref.count; ++i)
                    grow(b, boxes[items[i]].lo, boxes[items[i]].hi);
                set_child_box(nodes[k], c, b);
            }
    });
    std::vector<BoxF>& node_box = node_box_;
    reserve_huge(node_box, nodes.size());
    node_box.resize(nodes.size());
    for (size_t k = nodes.size(); k-- > 0;) {
        Node& node = nodes[k];
        node_box[k] = empty_box;
        for (int c = 0; c < 2; ++c) {
            if (node.child[c].count == 0) set_child_box(node, c, node_box[node.child[c].first]);
            const BoxF b = child_box(node, c);
            grow(node_box[k], b.lo, b.hi);
        }
    }
    root_box = node_box[0];
}

void Bvh::widen() {
    reserve_huge(wide, nodes.size());  // never more wide nodes than nodes: no reallocation below
    wide.emplace_back();
    widen_todo_.assign(1, {0u, 0u});
    while (!widen_todo_.empty()) {
        const auto [node_index, wide_index] = widen_todo_.back();
        widen_todo_.pop_back();
        const Node& node = nodes[node_index];
        WideNode& out = wide[wide_index];
        auto set_lane = [&](int lane, const Node& holder, int c) {
            for (int a = 0; a < 3; ++a)
                out.box[a][0][lane] = holder.box[a][0][c], out.box[a][1][lane] = holder.box[a][1][c];
            out.child[lane] = holder.child[c];
        };
        for (int c = 0; c < 2; ++c) {
            if (node.child[c].count == 0) {
                const Node& child = nodes[node.child[c].first];
                set_lane(2 * c, child, 0);
                set_lane(2 * c + 1, child, 1);
            } else {
                set_lane(3 * c, node, c);
                const int unused = 2 * c + 1 - c;  // the other lane of the pair
                for (int a = 0; a < 3; ++a)
                    out.box[a][0][unused] = INFINITY, out.box[a][1][unused] = -INFINITY;
                out.child[unused] = {0, unused_lane};
            }
        }
        // Interior lanes get wide nodes of their own, side by side in lane order, widened depth
        // first from the last lane: the order in which build() made the nodes, which are then
        // read mostly in memory order.
        for (int lane = 0; lane < 4; ++lane)
            if (out.child[lane].count == 0) {
                const uint32_t grandchild = out.child[lane].first;
                out.child[lane].first = static_cast<uint32_t>(wide.size());
                wide.emplace_back();
                widen_todo_.push_back({grandchild, out.child[lane].first});
            }
    }
}

}  // namespace asb::reference
