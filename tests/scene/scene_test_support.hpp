// Helpers shared by the scene tests: small cases built in C++ and geometric checks.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "model/case_model.hpp"
#include "scene/generators.hpp"
#include "scene/scene.hpp"

namespace asb::scene::testing {

inline model::GeneratorCall call(std::string kind, std::map<std::string, double> params = {},
                                 uint64_t seed = 1) {
    model::GeneratorCall c;
    c.kind = std::move(kind);
    c.params = std::move(params);
    c.seed = seed;
    return c;
}

inline model::Geometry triangle_geometry(std::string name, model::TriangleSource source) {
    model::Geometry g;
    g.name = std::move(name);
    model::TriangleGeometry t;
    t.source = std::move(source);
    g.data = t;
    return g;
}

inline model::TriangleGeometry& triangles_of(model::Geometry& g) {
    return std::get<model::TriangleGeometry>(g.data);
}

// A case with the given geometries, one BLAS holding all of them and one identity instance.
inline model::Case single_blas_case(std::vector<model::Geometry> geometries) {
    model::Case c;
    c.name = "test";
    model::Blas blas;
    blas.name = "blas";
    for (const auto& g : geometries) blas.geometries.push_back(g.name);
    c.geometries = std::move(geometries);
    c.blases.push_back(blas);
    model::Instance instance;
    instance.blas = "blas";
    c.tlas.instances.push_back(instance);
    return c;
}

// Twice the signed xy area.
inline double orient2d(const model::Vec3& a, const model::Vec3& b, const model::Vec3& c) {
    return (static_cast<double>(b[0]) - a[0]) * (static_cast<double>(c[1]) - a[1]) -
           (static_cast<double>(b[1]) - a[1]) * (static_cast<double>(c[0]) - a[0]);
}

inline std::array<double, 3> face_normal(const Mesh& mesh, size_t t) {
    const auto& a = mesh.positions[mesh.indices[3 * t]];
    const auto& b = mesh.positions[mesh.indices[3 * t + 1]];
    const auto& c = mesh.positions[mesh.indices[3 * t + 2]];
    const std::array<double, 3> e1{double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const std::array<double, 3> e2{double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    return {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
}

// Directed edge (a -> b) -> how many triangles use it in that direction.
inline std::map<std::pair<uint32_t, uint32_t>, int> directed_edges(const Mesh& mesh) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) ++edges[{mesh.indices[3 * t + k], mesh.indices[3 * t + (k + 1) % 3]}];
    return edges;
}

}  // namespace asb::scene::testing
