#include "reference/decode.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace asb::reference {

float half_to_float(uint16_t h) {
    const uint32_t sign = (h >> 15) & 1u;
    const uint32_t exponent = (h >> 10) & 0x1Fu;
    const uint32_t mantissa = h & 0x3FFu;
    float magnitude;
    if (exponent == 0) {
        magnitude = std::ldexp(static_cast<float>(mantissa), -24);
    } else if (exponent == 31) {
        magnitude = mantissa == 0 ? INFINITY : NAN;
    } else {
        magnitude = std::ldexp(static_cast<float>(mantissa | 0x400u), static_cast<int>(exponent) - 25);
    }
    return sign ? -magnitude : magnitude;
}

float snorm16_to_float(int16_t c) {
    return std::max(static_cast<float>(c) / 32767.0f, -1.0f);
}

namespace {

template <typename T>
T load(const std::vector<std::byte>& bytes, uint64_t offset) {
    if (offset + sizeof(T) > bytes.size()) throw std::out_of_range("reference: read past the input bytes");
    T value;
    std::memcpy(&value, bytes.data() + offset, sizeof(T));
    return value;
}

}  // namespace

void decode_vertex(const scene::TriangleGeometry& g, uint64_t vertex_index, float out[3]) {
    decode_vertex_at(g, vertex_index * g.vertex_stride, out);
}

void decode_vertex_at(const scene::TriangleGeometry& g, uint64_t base, float out[3]) {
    const auto& b = g.vertex_bytes;
    switch (g.vertex_format) {
        case model::VertexFormat::r32g32b32_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = load<float>(b, base + 4 * i);
            break;
        case model::VertexFormat::r32g32_sfloat:
            for (int i = 0; i < 2; ++i) out[i] = load<float>(b, base + 4 * i);
            out[2] = 0.0f;
            break;
        case model::VertexFormat::r16g16b16a16_sfloat:
            for (int i = 0; i < 3; ++i) out[i] = half_to_float(load<uint16_t>(b, base + 2 * i));
            break;
        case model::VertexFormat::r16g16_sfloat:
            for (int i = 0; i < 2; ++i) out[i] = half_to_float(load<uint16_t>(b, base + 2 * i));
            out[2] = 0.0f;
            break;
        case model::VertexFormat::r16g16b16a16_snorm:
            for (int i = 0; i < 3; ++i) out[i] = snorm16_to_float(load<int16_t>(b, base + 2 * i));
            break;
        case model::VertexFormat::r16g16_snorm:
            for (int i = 0; i < 2; ++i) out[i] = snorm16_to_float(load<int16_t>(b, base + 2 * i));
            out[2] = 0.0f;
            break;
        default:
            throw std::invalid_argument("reference: unknown vertex format");
    }
}

namespace {

DecodedGeometry decode_triangles(const scene::Geometry& geo) {
    const auto& g = geo.triangles;
    DecodedGeometry out;
    out.flags = geo.flags;
    out.primitive_count = geo.primitive_count;
    out.data.resize(size_t{geo.primitive_count} * 9);
    out.active.assign(geo.primitive_count, 1);
    out.degenerate.assign(geo.primitive_count, 0);
    bool has_transform = !g.transform_bytes.empty();
    std::array<double, 12> m{};
    if (has_transform) {
        for (int i = 0; i < 12; ++i) m[i] = load<float>(g.transform_bytes, geo.transform_offset + 4ull * i);
    }
    const uint32_t index_size = g.index_type == model::IndexType::uint16 ? 2 : 4;
    for (uint32_t j = 0; j < geo.primitive_count; ++j) {
        double* v = &out.data[size_t{j} * 9];
        bool nan_x = false;
        for (int k = 0; k < 3; ++k) {
            uint64_t byte;
            if (g.index_type == model::IndexType::none) {
                // primitiveOffset + stride * firstVertex, then 3j + k vertices on.
                byte = geo.primitive_offset + uint64_t{g.vertex_stride} * (geo.first_vertex + 3ull * j + k);
            } else {
                const uint64_t at = geo.primitive_offset + uint64_t{index_size} * (3ull * j + k);
                const uint64_t index =
                    index_size == 2 ? load<uint16_t>(g.index_bytes, at) : load<uint32_t>(g.index_bytes, at);
                byte = (index + geo.first_vertex) * g.vertex_stride;
            }
            float p[3];
            decode_vertex_at(g, byte, p);
            if (std::isnan(p[0])) nan_x = true;
            for (int c = 0; c < 3; ++c) v[3 * k + c] = p[c];
        }
        if (nan_x) {
            out.active[j] = 0;
            continue;
        }
        if (has_transform) {
            for (int k = 0; k < 3; ++k) {
                const double x = v[3 * k], y = v[3 * k + 1], z = v[3 * k + 2];
                for (int r = 0; r < 3; ++r)
                    v[3 * k + r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
            }
        }
        const double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]};
        const double e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
        const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                             e1[0] * e2[1] - e1[1] * e2[0]};
        if (n[0] == 0 && n[1] == 0 && n[2] == 0) out.degenerate[j] = 1;
    }
    return out;
}

DecodedGeometry decode_aabbs(const scene::Geometry& geo) {
    DecodedGeometry out;
    out.is_aabb = true;
    out.flags = geo.flags;
    out.shape = geo.aabbs.shape;
    out.primitive_count = geo.primitive_count;
    out.data.resize(size_t{geo.primitive_count} * 6);
    out.active.assign(geo.primitive_count, 1);
    out.degenerate.assign(geo.primitive_count, 0);
    for (uint32_t j = 0; j < geo.primitive_count; ++j) {
        const uint64_t base = geo.primitive_offset + uint64_t{geo.aabbs.stride} * j;
        for (int c = 0; c < 6; ++c)
            out.data[size_t{j} * 6 + c] = load<float>(geo.aabbs.aabb_bytes, base + 4ull * c);
        if (std::isnan(out.data[size_t{j} * 6])) out.active[j] = 0;
    }
    return out;
}

}  // namespace

std::vector<DecodedGeometry> decode_blas(const scene::BlasState& state) {
    std::vector<DecodedGeometry> out;
    out.reserve(state.geometries.size());
    for (const auto& g : state.geometries)
        out.push_back(g.is_triangles ? decode_triangles(g) : decode_aabbs(g));
    return out;
}

void Bvh::build(const std::vector<double>& boxes) {
    const size_t n = boxes.size() / 6;
    nodes.clear();
    items.resize(n);
    for (size_t i = 0; i < n; ++i) items[i] = static_cast<uint32_t>(i);
    if (n == 0) return;
    std::vector<double> centroid(n * 3);
    for (size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) centroid[i * 3 + a] = 0.5 * (boxes[i * 6 + a] + boxes[i * 6 + 3 + a]);
    nodes.reserve(2 * n);
    struct Task {
        uint32_t node, begin, end, depth;
    };
    std::vector<Task> stack;
    nodes.push_back({});
    stack.push_back({0, 0, static_cast<uint32_t>(n), 0});
    constexpr int bin_count = 16;
    constexpr uint32_t leaf_size = 4;
    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        Node node{};
        double clo[3], chi[3];
        for (int a = 0; a < 3; ++a) node.lo[a] = clo[a] = INFINITY, node.hi[a] = chi[a] = -INFINITY;
        for (uint32_t i = task.begin; i < task.end; ++i) {
            const uint32_t it = items[i];
            for (int a = 0; a < 3; ++a) {
                node.lo[a] = std::min(node.lo[a], boxes[it * 6 + a]);
                node.hi[a] = std::max(node.hi[a], boxes[it * 6 + 3 + a]);
                clo[a] = std::min(clo[a], centroid[it * 3 + a]);
                chi[a] = std::max(chi[a], centroid[it * 3 + a]);
            }
        }
        const uint32_t count = task.end - task.begin;
        int best_axis = -1;
        int best_split = 0;
        double best_cost = INFINITY;
        // Past depth 64 split in the middle, so no tree is deeper than 64 + log2(n) (the traversal
        // stacks hold 128 entries).
        if (count > leaf_size && task.depth < 64) {
            for (int a = 0; a < 3; ++a) {
                const double extent = chi[a] - clo[a];
                if (!(extent > 0)) continue;
                double blo[bin_count][3], bhi[bin_count][3];
                uint32_t bcount[bin_count] = {};
                for (int b = 0; b < bin_count; ++b)
                    for (int c = 0; c < 3; ++c) blo[b][c] = INFINITY, bhi[b][c] = -INFINITY;
                for (uint32_t i = task.begin; i < task.end; ++i) {
                    const uint32_t it = items[i];
                    int b = static_cast<int>((centroid[it * 3 + a] - clo[a]) / extent * bin_count);
                    b = std::clamp(b, 0, bin_count - 1);
                    ++bcount[b];
                    for (int c = 0; c < 3; ++c) {
                        blo[b][c] = std::min(blo[b][c], boxes[it * 6 + c]);
                        bhi[b][c] = std::max(bhi[b][c], boxes[it * 6 + 3 + c]);
                    }
                }
                auto area = [](const double* lo, const double* hi) {
                    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
                    return dx < 0 ? 0.0 : dx * dy + dy * dz + dz * dx;
                };
                double right_area[bin_count];
                uint32_t right_count[bin_count];
                double rlo[3] = {INFINITY, INFINITY, INFINITY}, rhi[3] = {-INFINITY, -INFINITY, -INFINITY};
                uint32_t rc = 0;
                for (int b = bin_count - 1; b > 0; --b) {
                    rc += bcount[b];
                    for (int c = 0; c < 3; ++c)
                        rlo[c] = std::min(rlo[c], blo[b][c]), rhi[c] = std::max(rhi[c], bhi[b][c]);
                    right_area[b] = area(rlo, rhi);
                    right_count[b] = rc;
                }
                double llo[3] = {INFINITY, INFINITY, INFINITY}, lhi[3] = {-INFINITY, -INFINITY, -INFINITY};
                uint32_t lc = 0;
                for (int b = 0; b < bin_count - 1; ++b) {
                    lc += bcount[b];
                    for (int c = 0; c < 3; ++c)
                        llo[c] = std::min(llo[c], blo[b][c]), lhi[c] = std::max(lhi[c], bhi[b][c]);
                    if (lc == 0 || right_count[b + 1] == 0) continue;
                    const double cost = area(llo, lhi) * lc + right_area[b + 1] * right_count[b + 1];
                    if (cost < best_cost) best_cost = cost, best_axis = a, best_split = b + 1;
                }
            }
        }
        if (best_axis < 0 && count <= leaf_size) {
            node.first = task.begin;
            node.count = count;
            nodes[task.node] = node;
            continue;
        }
        uint32_t mid;
        node.axis = best_axis < 0 ? 0 : static_cast<uint32_t>(best_axis);
        if (best_axis < 0) {
            mid = task.begin + count / 2;  // all centroids coincide: split in the middle
        } else {
            const double extent = chi[best_axis] - clo[best_axis];
            auto* mid_ptr =
                std::partition(items.data() + task.begin, items.data() + task.end, [&](uint32_t it) {
                    int b = static_cast<int>((centroid[it * 3 + best_axis] - clo[best_axis]) / extent *
                                             bin_count);
                    return std::clamp(b, 0, bin_count - 1) < best_split;
                });
            mid = static_cast<uint32_t>(mid_ptr - items.data());
        }
        const auto left = static_cast<uint32_t>(nodes.size());
        nodes.push_back({});
        nodes.push_back({});
        node.first = left;
        node.count = 0;
        nodes[task.node] = node;
        stack.push_back({left + 1, mid, task.end, task.depth + 1});
        stack.push_back({left, task.begin, mid, task.depth + 1});
    }
}

}  // namespace asb::reference
