#include "scene/content_hash.hpp"

#include "scene/scene.hpp"

namespace asb::scene {
namespace {

using io::Digester;

void hash_geometry(Digester& hasher, const Geometry& geometry) {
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
        hasher.add_u64(a.reports.size());
        for (const auto& list : a.reports) {
            hasher.add_u64(list.size());
            for (const auto& r : list) {
                hasher.add_bytes(std::as_bytes(std::span(&r.t, 1)));
                hasher.add_u32(r.hit_kind);
                hasher.add_u32(r.after_any_hit ? 1 + static_cast<uint32_t>(*r.after_any_hit) : 0);
            }
        }
    }
}

void hash_state(Digester& hasher, const BlasState& state) {
    hasher.add_u64(state.geometries.size());
    for (const Geometry& geometry : state.geometries) hash_geometry(hasher, geometry);
}

}  // namespace

io::Digest hash_blas(const Blas& blas) {
    Digester hasher;
    hasher.add_u32(blas.build_flags);
    hasher.add_u32(blas.compact ? 1 : 0);
    hasher.add_u32(blas.serialize ? 1 : 0);
    hasher.add_u32((blas.ops.clone ? 1u : 0u) | (blas.ops.create_generic ? 2u : 0u) | (blas.ops.pointer_layout ? 4u : 0u) |
                   (blas.ops.update_out_of_place ? 8u : 0u) | (blas.ops.shared_buffer ? 16u : 0u));
    hash_state(hasher, blas.built);
    hasher.add_u64(blas.updates.size());
    for (const BlasState& state : blas.updates) hash_state(hasher, state);
    return hasher.finish();
}

io::Digest hash_ray_batch(const RayBatch& batch) {
    Digester hasher;
    hasher.add_bytes(std::as_bytes(std::span(batch.rays)));
    hasher.add_u32(batch.launch_width);
    hasher.add_u32(batch.launch_height);
    hasher.add_u32(batch.flags);
    hasher.add_u32(batch.cull_mask);
    hasher.add_u32(batch.sbt_offset);
    hasher.add_u32(batch.sbt_stride);
    hasher.add_u32(batch.miss_index);
    hasher.add_u32(batch.pipeline_flags);
    // Only where they differ from the defaults, so that earlier batches keep their digests.
    if (batch.launch_depth != 1 || batch.launch_command != model::LaunchCommand::trace_rays ||
        batch.null_tlas) {
        hasher.add_u32(batch.launch_depth);
        hasher.add_u32(static_cast<uint32_t>(batch.launch_command));
        hasher.add_u32(batch.null_tlas ? 1 : 0);
    }
    if (batch.per_ray()) {
        hasher.add_u64(batch.argument_sets.size());
        for (const RayArguments& a : batch.argument_sets)
            for (uint32_t word : {a.flags, a.cull_mask, a.sbt_offset, a.sbt_stride, a.miss_index}) hasher.add_u32(word);
        hasher.add_bytes(std::as_bytes(std::span(batch.argument_of_ray)));
    }
    return hasher.finish();
}

}  // namespace asb::scene
