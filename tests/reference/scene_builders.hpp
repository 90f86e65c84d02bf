// Test helpers: scene::Scene values laid out by hand (float3 vertex bytes, uint32 indices, AABB
// records), independent of the scene stage's build_scene.
#pragma once

#include <array>
#include <cstring>
#include <vector>

#include "model/case_model.hpp"
#include "scene/scene.hpp"

namespace asb::testing {

template <typename T>
inline void append_bytes(std::vector<std::byte>& out, const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    out.insert(out.end(), p, p + sizeof(T));
}

using P3 = std::array<float, 3>;

inline scene::Geometry triangles(const std::vector<P3>& positions, const std::vector<uint32_t>& indices,
                                 uint32_t flags = model::geometry_flag::opaque) {
    scene::Geometry g;
    g.is_triangles = true;
    g.flags = flags;
    g.triangles.vertex_format = model::VertexFormat::r32g32b32_sfloat;
    g.triangles.vertex_stride = 12;
    g.triangles.vertex_count = static_cast<uint32_t>(positions.size());
    for (const auto& p : positions)
        for (float c : p) append_bytes(g.triangles.vertex_bytes, c);
    if (indices.empty()) {
        g.triangles.index_type = model::IndexType::none;
        g.primitive_count = static_cast<uint32_t>(positions.size() / 3);
    } else {
        g.triangles.index_type = model::IndexType::uint32;
        for (uint32_t i : indices) append_bytes(g.triangles.index_bytes, i);
        g.primitive_count = static_cast<uint32_t>(indices.size() / 3);
    }
    return g;
}

inline void set_geometry_transform(scene::Geometry& g, const model::Matrix3x4& m) {
    g.triangles.transform_bytes.clear();
    for (float c : m) append_bytes(g.triangles.transform_bytes, c);
    g.transform_offset = 0;
}

inline scene::Geometry aabbs(const std::vector<std::array<float, 6>>& boxes,
                             model::AabbShape shape = model::AabbShape::box,
                             uint32_t flags = model::geometry_flag::opaque) {
    scene::Geometry g;
    g.is_triangles = false;
    g.flags = flags;
    g.aabbs.stride = 24;
    g.aabbs.shape = shape;
    for (const auto& b : boxes)
        for (float c : b) append_bytes(g.aabbs.aabb_bytes, c);
    g.primitive_count = static_cast<uint32_t>(boxes.size());
    return g;
}

inline scene::Instance instance(int32_t blas, const model::Matrix3x4& m = model::identity_3x4,
                                uint32_t custom = 0, uint32_t flags = 0, uint32_t mask = 0xFF,
                                uint32_t sbt_offset = 0) {
    scene::Instance i;
    i.blas = blas;
    i.transform = m;
    i.custom_index = custom;
    i.flags = flags;
    i.mask = mask;
    i.sbt_offset = sbt_offset;
    return i;
}

inline scene::Ray ray(P3 o, P3 d, float tmin = 0.0f, float tmax = 1e30f) {
    scene::Ray r{};
    for (int a = 0; a < 3; ++a) r.origin[a] = o[a], r.direction[a] = d[a];
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

inline scene::RayBatch batch(std::vector<scene::Ray> rays, uint32_t flags = 0) {
    scene::RayBatch b;
    b.name = "test";
    b.rays = std::move(rays);
    b.launch_width = static_cast<uint32_t>(b.rays.size());
    b.launch_height = 1;
    b.flags = flags;
    return b;
}

// A scene with one BLAS per geometry list and the given instances.
inline scene::Scene make_scene(std::vector<std::vector<scene::Geometry>> blases,
                               std::vector<scene::Instance> instances) {
    scene::Scene s;
    s.case_name = "test";
    for (auto& geos : blases) {
        scene::Blas b;
        b.built.geometries = std::move(geos);
        s.blases.push_back(std::move(b));
    }
    s.tlas.instances = std::move(instances);
    return s;
}

// A regular nx x ny grid of quads (two triangles each) in the z = z0 plane over [0, size]^2.
inline scene::Geometry grid(uint32_t nx, uint32_t ny, float size, float z0 = 0.0f) {
    std::vector<P3> positions;
    std::vector<uint32_t> indices;
    for (uint32_t y = 0; y <= ny; ++y)
        for (uint32_t x = 0; x <= nx; ++x)
            positions.push_back({size * static_cast<float>(x) / static_cast<float>(nx),
                                 size * static_cast<float>(y) / static_cast<float>(ny), z0});
    for (uint32_t y = 0; y < ny; ++y)
        for (uint32_t x = 0; x < nx; ++x) {
            const uint32_t a = y * (nx + 1) + x, b = a + 1, c = a + nx + 1, d = c + 1;
            indices.insert(indices.end(), {a, b, d, a, d, c});
        }
    return triangles(positions, indices);
}

}  // namespace asb::testing
