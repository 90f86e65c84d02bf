#include "scene/content_hash.hpp"

#include <bit>
#include <cstring>

#include "scene/scene.hpp"

namespace asb::scene {
namespace {

uint64_t load_little_endian(const std::byte* data) {
    uint64_t word;
    std::memcpy(&word, data, sizeof word);
    if constexpr (std::endian::native == std::endian::big) {
        uint64_t swapped = 0;
        for (int i = 0; i < 8; ++i) swapped = (swapped << 8) | ((word >> (8 * i)) & 0xFFu);
        word = swapped;
    }
    return word;
}

uint64_t rotl(uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

void hash_geometry(ContentHasher& hasher, const Geometry& geometry) {
    hasher.add_u32(geometry.is_triangles ? 1 : 0);
    hasher.add_u32(geometry.flags);
    hasher.add_u32(geometry.primitive_count);
    hasher.add_u32(geometry.primitive_offset);
    hasher.add_u32(geometry.first_vertex);
    hasher.add_u32(geometry.transform_offset);
    if (geometry.is_triangles) {
        const TriangleGeometry& t = geometry.triangles;
        hasher.add_u32(static_cast<uint32_t>(t.vertex_format));
        hasher.add_u32(t.vertex_stride);
        hasher.add_u32(t.vertex_count);
        hasher.add_bytes(t.vertex_bytes);
        hasher.add_u32(static_cast<uint32_t>(t.index_type));
        hasher.add_bytes(t.index_bytes);
        hasher.add_bytes(t.transform_bytes);
    } else {
        const AabbGeometry& a = geometry.aabbs;
        hasher.add_u32(a.stride);
        hasher.add_u32(static_cast<uint32_t>(a.shape));
        hasher.add_bytes(a.aabb_bytes);
    }
}

void hash_state(ContentHasher& hasher, const BlasState& state) {
    hasher.add_u64(state.geometries.size());
    for (const Geometry& geometry : state.geometries) hash_geometry(hasher, geometry);
}

}  // namespace

void ContentHasher::absorb(uint64_t word) {
    uint64_t m = word * 0x9E3779B97F4A7C15ull;
    m ^= m >> 29;
    state_ = rotl((state_ ^ m) * 0xBF58476D1CE4E5B9ull, 27);
    ++words_;
}

void ContentHasher::add_bytes(std::span<const std::byte> bytes) {
    absorb(bytes.size());
    const std::byte* data = bytes.data();
    size_t remaining = bytes.size();
    while (remaining >= 8) {
        absorb(load_little_endian(data));
        data += 8;
        remaining -= 8;
    }
    if (remaining > 0) {
        uint64_t tail = 0;
        for (size_t i = 0; i < remaining; ++i)
            tail |= static_cast<uint64_t>(std::to_integer<uint8_t>(data[i])) << (8 * i);
        absorb(tail);
    }
}

void ContentHasher::add_u64(uint64_t value) {
    absorb(value);
}

void ContentHasher::add_f32(float value) {
    absorb(std::bit_cast<uint32_t>(value));
}

uint64_t ContentHasher::finish() const {
    uint64_t z = state_ ^ (words_ * 0x94D049BB133111EBull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

uint64_t hash_blas(const Blas& blas) {
    ContentHasher hasher;
    hasher.add_u32(blas.build_flags);
    hasher.add_u32(blas.compact ? 1 : 0);
    hasher.add_u32(blas.serialize ? 1 : 0);
    hash_state(hasher, blas.built);
    hasher.add_u64(blas.updates.size());
    for (const BlasState& state : blas.updates) hash_state(hasher, state);
    return hasher.finish();
}

uint64_t hash_ray_batch(const RayBatch& batch) {
    ContentHasher hasher;
    hasher.add_bytes(std::as_bytes(std::span(batch.rays)));
    hasher.add_u32(batch.launch_width);
    hasher.add_u32(batch.launch_height);
    hasher.add_u32(batch.flags);
    hasher.add_u32(batch.cull_mask);
    hasher.add_u32(batch.sbt_offset);
    hasher.add_u32(batch.sbt_stride);
    hasher.add_u32(batch.miss_index);
    hasher.add_u32(batch.pipeline_flags);
    return hasher.finish();
}

}  // namespace asb::scene
