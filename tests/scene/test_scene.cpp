// Generators, rays, instances, updates, determinism and content hashes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>

#include "scene/encoding.hpp"
#include "scene/generators.hpp"
#include "scene/numeric.hpp"
#include "scene/scene.hpp"
#include "scene_test_support.hpp"

namespace asb::scene {
namespace {

using testing::call;
using testing::directed_edges;
using testing::face_normal;
using testing::orient2d;
using testing::single_blas_case;
using testing::triangle_geometry;

std::string error_pointer(auto&& action) {
    try {
        action();
    } catch (const SceneError& error) {
        EXPECT_FALSE(error.message.empty());
        return error.pointer;
    }
    return "<no error>";
}

TEST(Numeric, SinCosMatchesTheCLibraryClosely) {
    for (double x = -20.0; x <= 20.0; x += 0.0137) {
        const SinCos sc = sin_cos(x);
        EXPECT_NEAR(sc.sin, std::sin(x), 4e-16);
        EXPECT_NEAR(sc.cos, std::cos(x), 4e-16);
    }
    const SinCos quarter = sin_cos_turn(1, 4);
    EXPECT_EQ(quarter.sin, 1.0);
    EXPECT_EQ(quarter.cos, 0.0);
}

TEST(Numeric, HalfConversionRoundTripsEveryHalfValue) {
    for (uint32_t bits = 0; bits < 0x10000; ++bits) {
        const auto half = static_cast<uint16_t>(bits);
        const float value = half_to_float(half);
        if (std::isnan(value)) {
            EXPECT_TRUE(std::isnan(half_to_float(float_to_half(value))));
            continue;
        }
        EXPECT_EQ(float_to_half(value), half) << bits;
    }
    // Round to nearest even between neighbours: 1 + 2^-11 is halfway between 1 and 1 + 2^-10.
    EXPECT_EQ(half_to_float(float_to_half(1.0f + 0x1.0p-11f)), 1.0f);
    EXPECT_EQ(half_to_float(float_to_half(1.0f + 3 * 0x1.0p-11f)), 1.0f + 0x1.0p-9f);
    EXPECT_TRUE(std::isinf(half_to_float(float_to_half(70000.0f))));
}

TEST(Params, CheckedAgainstTheTable) {
    EXPECT_EQ(error_pointer([] { generate_triangles(call("nope"), "/geometries/0/generator"); }),
              "/geometries/0/generator/kind");
    EXPECT_EQ(error_pointer([] { generate_triangles(call("grid", {{"bogus", 1}}), "/g"); }), "/g/bogus");
    EXPECT_EQ(error_pointer([] { generate_triangles(call("grid", {{"nx", 0}}), "/g"); }), "/g/nx");
    EXPECT_EQ(error_pointer([] { generate_triangles(call("grid", {{"nx", 2.5}}), "/g"); }), "/g/nx");
    EXPECT_EQ(error_pointer([] { generate_triangles(call("soup"), "/g"); }), "/g");  // count is required
    const Mesh defaults = generate_triangles(call("grid"), "/g");
    EXPECT_EQ(defaults.triangle_count(), 2u * 8 * 8);  // nx = ny = 8 by default
}

TEST(Generators, GridCountsAndWinding) {
    const Mesh mesh = generate_triangles(call("grid", {{"nx", 5}, {"ny", 3}, {"size", 4}, {"z", 1.5}}), "/g");
    EXPECT_EQ(mesh.positions.size(), 6u * 4);
    EXPECT_EQ(mesh.triangle_count(), 2u * 5 * 3);
    for (size_t t = 0; t < mesh.triangle_count(); ++t) EXPECT_GT(face_normal(mesh, t)[2], 0.0);
    const Bounds b = mesh_bounds(mesh);
    EXPECT_EQ(b.min[0], -2.0);
    EXPECT_EQ(b.max[1], 2.0);
    EXPECT_EQ(b.min[2], 1.5);
    EXPECT_EQ(b.max[2], 1.5);
}

TEST(Generators, IcosphereIsClosedAndOutward) {
    for (int subdivisions = 0; subdivisions <= 3; ++subdivisions) {
        const Mesh mesh =
            generate_triangles(call("icosphere", {{"subdivisions", subdivisions}, {"radius", 2}}), "/g");
        const size_t faces = 20u << (2 * subdivisions);
        EXPECT_EQ(mesh.triangle_count(), faces);
        EXPECT_EQ(mesh.positions.size(), faces / 2 + 2);  // Euler: V - E + F = 2, E = 3F/2
        const auto edges = directed_edges(mesh);
        for (const auto& [edge, count] : edges) {
            EXPECT_EQ(count, 1);
            const auto reverse = edges.find({edge.second, edge.first});
            ASSERT_NE(reverse, edges.end());
            EXPECT_EQ(reverse->second, 1);
        }
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            const auto n = face_normal(mesh, t);
            const auto& p = mesh.positions[mesh.indices[3 * t]];
            EXPECT_GT(n[0] * p[0] + n[1] * p[1] + n[2] * p[2], 0.0);
        }
        for (const auto& p : mesh.positions)
            EXPECT_NEAR(std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2]), 2.0,
                        1e-6);
    }
}

TEST(Generators, SoupIsIndependentAndNonDegenerate) {
    const Mesh mesh = generate_triangles(call("soup", {{"count", 200}, {"extent", 5}, {"size", 1}}), "/g");
    EXPECT_EQ(mesh.triangle_count(), 200u);
    EXPECT_EQ(mesh.positions.size(), 600u);
    EXPECT_EQ(std::set<uint32_t>(mesh.indices.begin(), mesh.indices.end()).size(), 600u);
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const auto n = face_normal(mesh, t);
        EXPECT_GT(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 0.0);
    }
    const Bounds b = mesh_bounds(mesh);
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_GE(b.min[axis], -5.5);
        EXPECT_LE(b.max[axis], 5.5);
    }
}

TEST(Generators, ClosedFanSharesEverySpokeTwiceWithConsistentWinding) {
    for (const int valence : {3, 8, 13, 64}) {
        const Mesh mesh = generate_triangles(call("closed_fan", {{"valence", valence}}), "/g");
        EXPECT_EQ(mesh.triangle_count(), size_t(valence));
        const auto edges = directed_edges(mesh);
        for (uint32_t v = 1; v <= uint32_t(valence); ++v) {
            // Spoke 0-v: used once outwards and once inwards (opposite directions, same winding).
            EXPECT_EQ(edges.count({0u, v}), 1u);
            EXPECT_EQ(edges.count({v, 0u}), 1u);
        }
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            EXPECT_EQ(mesh.indices[3 * t], 0u);  // every triangle holds the centre
            EXPECT_GT(face_normal(mesh, t)[2], 0.0);
        }
        for (const auto& p : mesh.positions) EXPECT_EQ(p[2], 0.0f);
    }
}

// Every vertex that lies on an edge (a, b) is a or b: no T-junctions. Exact on the
// generator's power-of-two grid.
void expect_no_t_junctions(const Mesh& mesh) {
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    for (const auto& [a, b] : edges) {
        const auto& pa = mesh.positions[a];
        const auto& pb = mesh.positions[b];
        for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
            if (v == a || v == b) continue;
            const auto& p = mesh.positions[v];
            if (orient2d(pa, pb, p) != 0) continue;
            const bool inside_x = std::min(pa[0], pb[0]) <= p[0] && p[0] <= std::max(pa[0], pb[0]);
            const bool inside_y = std::min(pa[1], pb[1]) <= p[1] && p[1] <= std::max(pa[1], pb[1]);
            EXPECT_FALSE(inside_x && inside_y) << "vertex " << v << " lies on edge " << a << "-" << b;
        }
    }
}

TEST(Generators, SubdividedSquareKeepsAreaAndHasNoTJunctions) {
    for (const int target : {2, 64, 257, 1000}) {
        const Mesh mesh =
            generate_triangles(call("subdivided_square", {{"triangles", target}, {"size", 2}}), "/g");
        EXPECT_EQ(mesh.triangle_count(), size_t(target & ~1));
        double area = 0;
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            const double twice =
                orient2d(mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
                         mesh.positions[mesh.indices[3 * t + 2]]);
            EXPECT_GT(twice, 0.0);
            area += 0.5 * twice;
        }
        EXPECT_DOUBLE_EQ(area, 4.0);
        // Interior edges are shared by two triangles in opposite directions; the rest lie on the border.
        const auto edges = directed_edges(mesh);
        for (const auto& [edge, count] : edges) {
            EXPECT_EQ(count, 1);
            if (!edges.contains({edge.second, edge.first})) {
                const auto& a = mesh.positions[edge.first];
                const auto& b = mesh.positions[edge.second];
                const bool border =
                    (a[0] == b[0] && std::fabs(a[0]) == 1.0f) || (a[1] == b[1] && std::fabs(a[1]) == 1.0f);
                EXPECT_TRUE(border);
            }
        }
        if (target <= 257) expect_no_t_junctions(mesh);
    }
    const Mesh raised =
        generate_triangles(call("subdivided_square", {{"triangles", 100}, {"z_variation", 0.5}}), "/g");
    bool any_raised = false;
    for (const auto& p : raised.positions) {
        EXPECT_LE(std::fabs(p[2]), 0.5f);
        any_raised = any_raised || p[2] != 0.0f;
    }
    EXPECT_TRUE(any_raised);
}

TEST(Generators, DegenerateMixInterleavesEachKind) {
    const Mesh mesh = generate_triangles(call("degenerate_mix", {{"count", 3}}), "/g");
    ASSERT_EQ(mesh.triangle_count(), 24u);
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const uint32_t* v = &mesh.indices[3 * t];
        const auto &a = mesh.positions[v[0]], &b = mesh.positions[v[1]], &c = mesh.positions[v[2]];
        switch (t % 8) {
            case 1:
                EXPECT_TRUE(a == b && b == c);
                break;
            case 3:
                EXPECT_TRUE(a != b && b != c && a[1] == b[1] && b[1] == c[1] && a[2] == c[2]);
                break;
            case 5:
                EXPECT_EQ(v[0], v[1]);
                break;
            case 7:
                EXPECT_TRUE(std::isnan(a[0]) && !std::isnan(a[1]) && !std::isnan(b[0]));
                break;
            default:
                EXPECT_GT(orient2d(a, b, c), 0.0);
                break;
        }
    }
}

TEST(Generators, AabbGenerators) {
    const auto grid =
        generate_aabbs(call("box_grid", {{"nx", 3}, {"ny", 2}, {"size", 6}, {"fill", 0.5}}), "/g");
    ASSERT_EQ(grid.size(), 6u);
    for (const auto& box : grid) {
        EXPECT_FLOAT_EQ(box.min_max[3] - box.min_max[0], 1.0f);  // half of the 2-wide cell
        EXPECT_FLOAT_EQ(box.min_max[4] - box.min_max[1], 1.5f);
        EXPECT_FLOAT_EQ(box.min_max[2], -box.min_max[5]);
    }
    const auto scatter =
        generate_aabbs(call("box_scatter", {{"count", 50}, {"extent", 3}, {"size", 0.5}}), "/g");
    ASSERT_EQ(scatter.size(), 50u);
    for (const auto& box : scatter)
        for (int axis = 0; axis < 3; ++axis) {
            EXPECT_FLOAT_EQ(box.min_max[axis + 3] - box.min_max[axis], 0.5f);
            EXPECT_GE(box.min_max[axis], -3.25f);
        }
}

TEST(Determinism, SameSeedSameBytesDifferentSeedDifferentBytes) {
    auto soup = [](uint64_t seed) {
        return generate_triangles(call("soup", {{"count", 64}}, seed), "/g").positions;
    };
    EXPECT_EQ(soup(7), soup(7));
    EXPECT_NE(soup(7), soup(8));
    auto square = [](uint64_t seed) {
        return generate_triangles(call("subdivided_square", {{"triangles", 64}}, seed), "/g").positions;
    };
    EXPECT_EQ(square(3), square(3));
    EXPECT_NE(square(3), square(4));
    auto boxes = [](uint64_t seed) {
        return generate_aabbs(call("box_scatter", {{"count", 10}}, seed), "/g");
    };
    EXPECT_EQ(boxes(1), boxes(1));
    EXPECT_NE(boxes(1), boxes(2));
    auto scatter = [](uint64_t seed) {
        return generate_instance_transforms(call("scatter", {{"count", 10}}, seed), "/g");
    };
    EXPECT_EQ(scatter(5), scatter(5));
    EXPECT_NE(scatter(5), scatter(6));
    auto random_rays = [](uint64_t seed) {
        RayContext context;
        context.world_bounds.add(-1, -1, -1);
        context.world_bounds.add(1, 1, 1);
        const auto rays = generate_rays(call("random", {{"count", 32}}, seed), context, "/r").rays;
        std::vector<std::byte> bytes(rays.size() * sizeof(Ray));
        std::memcpy(bytes.data(), rays.data(), bytes.size());
        return bytes;
    };
    EXPECT_EQ(random_rays(9), random_rays(9));
    EXPECT_NE(random_rays(9), random_rays(10));
}

TEST(Order, SortedAndShuffledArePermutationsOfTheSameTriangles) {
    const Mesh original = generate_triangles(call("grid", {{"nx", 16}, {"ny", 16}}), "/g");
    auto triangles = [](const Mesh& mesh) {
        std::multiset<std::array<uint32_t, 3>> set;
        for (size_t t = 0; t < mesh.triangle_count(); ++t)
            set.insert({mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]});
        return set;
    };
    auto path_length = [](const Mesh& mesh) {
        double length = 0;
        for (size_t t = 1; t < mesh.triangle_count(); ++t) {
            const auto& p = mesh.positions[mesh.indices[3 * t]];
            const auto& q = mesh.positions[mesh.indices[3 * t - 3]];
            length += std::hypot(double(p[0]) - q[0], double(p[1]) - q[1]);
        }
        return length;
    };
    Mesh sorted = original, shuffled = original, shuffled_again = original, other_seed = original;
    apply_order(model::PrimitiveOrder::spatially_sorted, 1, sorted);
    apply_order(model::PrimitiveOrder::shuffled, 42, shuffled);
    apply_order(model::PrimitiveOrder::shuffled, 42, shuffled_again);
    apply_order(model::PrimitiveOrder::shuffled, 43, other_seed);
    EXPECT_EQ(triangles(sorted), triangles(original));
    EXPECT_EQ(triangles(shuffled), triangles(original));
    EXPECT_EQ(sorted.positions, original.positions);
    EXPECT_NE(shuffled.indices, original.indices);
    EXPECT_EQ(shuffled.indices, shuffled_again.indices);
    EXPECT_NE(shuffled.indices, other_seed.indices);
    EXPECT_LT(path_length(sorted), 0.5 * path_length(shuffled));  // Morton order is local
}

RayContext unit_context() {
    RayContext context;
    context.world_bounds.add(-1, -1, -1);
    context.world_bounds.add(1, 1, 1);
    return context;
}

TEST(Rays, CameraLooksAtTheSceneFromOutside) {
    const auto rays = generate_rays(call("camera", {{"width", 33}, {"height", 17}}), unit_context(), "/r");
    EXPECT_EQ(rays.width, 33u);
    EXPECT_EQ(rays.height, 17u);
    ASSERT_EQ(rays.rays.size(), 33u * 17);
    const Ray& centre = rays.rays[8 * 33 + 16];
    double along = 0, distance2 = 0;
    for (int axis = 0; axis < 3; ++axis) {
        along += -double(centre.origin[axis]) * centre.direction[axis];
        distance2 += double(centre.origin[axis]) * centre.origin[axis];
    }
    EXPECT_GT(distance2, 3.0);                       // outside the bounding sphere
    EXPECT_NEAR(along, std::sqrt(distance2), 1e-5);  // the centre ray aims at the scene centre
    for (const Ray& ray : rays.rays) {
        const double length = std::sqrt(double(ray.direction[0]) * ray.direction[0] +
                                        double(ray.direction[1]) * ray.direction[1] +
                                        double(ray.direction[2]) * ray.direction[2]);
        EXPECT_NEAR(length, 1.0, 1e-6);
    }
}

TEST(Rays, OrthoGridShootsDownOverTheBounds) {
    const auto rays = generate_rays(call("ortho_grid", {{"width", 4}, {"height", 2}}), unit_context(), "/r");
    ASSERT_EQ(rays.rays.size(), 8u);
    EXPECT_EQ(rays.width, 4u);
    for (const Ray& ray : rays.rays) {
        EXPECT_GT(ray.origin[2], 1.0f);
        EXPECT_EQ(ray.direction[0], 0.0f);
        EXPECT_EQ(ray.direction[2], -1.0f);
        EXPECT_LT(std::fabs(ray.origin[0]), 1.0f);
    }
    EXPECT_FLOAT_EQ(rays.rays[1].origin[0] - rays.rays[0].origin[0], 0.5f);  // side 2 over 4 columns
}

TEST(Rays, RandomRaysHaveUnitDirections) {
    const auto rays = generate_rays(call("random", {{"count", 100}}), unit_context(), "/r");
    EXPECT_EQ(rays.width, 100u);
    EXPECT_EQ(rays.height, 1u);
    for (const Ray& ray : rays.rays) {
        const double length = std::sqrt(double(ray.direction[0]) * ray.direction[0] +
                                        double(ray.direction[1]) * ray.direction[1] +
                                        double(ray.direction[2]) * ray.direction[2]);
        EXPECT_NEAR(length, 1.0, 1e-6);
        for (int axis = 0; axis < 3; ++axis) EXPECT_LE(std::fabs(ray.origin[axis]), 2.0f);
    }
}

// Scale by 2^28 after checking that it gives exact integers.
int64_t exact_integer(float value) {
    const double scaled = std::ldexp(double(value), 28);
    EXPECT_EQ(scaled, std::floor(scaled)) << value;
    EXPECT_LT(std::fabs(scaled), std::ldexp(1.0, 31));
    return static_cast<int64_t>(scaled);
}

// Each at_edges target (origin + direction, exact for flat geometry and angle 0) lies exactly
// on some edge of the mesh, strictly between its ends, but for those counted inexact (an edge
// without an exact point: the nearest fp32 point to its midpoint); every shared edge gets one.
void expect_exact_edge_targets(const Mesh& mesh, bool every_edge) {
    RayContext context = unit_context();
    context.target_mesh = &mesh;
    const auto generated = generate_rays(call("at_edges"), context, "/r");
    if (every_edge) EXPECT_EQ(generated.inexact_targets, 0u);
    const auto& rays = generated.rays;
    uint64_t off_edge = 0;
    std::map<std::pair<uint32_t, uint32_t>, int> hits;
    const auto edges = directed_edges(mesh);
    for (const Ray& ray : rays) {
        EXPECT_EQ(ray.direction[0], 0.0f);
        EXPECT_EQ(ray.direction[1], 0.0f);
        const float target[3] = {ray.origin[0] + ray.direction[0], ray.origin[1] + ray.direction[1],
                                 ray.origin[2] + ray.direction[2]};
        EXPECT_EQ(target[2], 0.0f);
        const int64_t px = exact_integer(target[0]), py = exact_integer(target[1]);
        int found = 0;
        for (const auto& [edge, count] : edges) {
            if (edge.first > edge.second && edges.contains({edge.second, edge.first})) continue;
            const auto& a = mesh.positions[edge.first];
            const auto& b = mesh.positions[edge.second];
            const int64_t ax = exact_integer(a[0]), ay = exact_integer(a[1]);
            const int64_t bx = exact_integer(b[0]), by = exact_integer(b[1]);
            if ((bx - ax) * (py - ay) - (by - ay) * (px - ax) != 0) continue;
            const int64_t along = (px - ax) * (bx - ax) + (py - ay) * (by - ay);
            const int64_t length2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
            if (along > 0 && along < length2) {
                ++found;
                ++hits[{std::min(edge.first, edge.second), std::max(edge.first, edge.second)}];
            }
        }
        EXPECT_LE(found, 1) << "target (" << target[0] << ", " << target[1] << ")";
        if (found == 0) ++off_edge;
    }
    EXPECT_EQ(off_edge, generated.inexact_targets);  // the generator knows which targets it could not place
    for (const auto& [edge, count] : edges) {
        if (!edges.contains({edge.second, edge.first}) && !every_edge) continue;  // boundary edge
        EXPECT_EQ((hits[{std::min(edge.first, edge.second), std::max(edge.first, edge.second)}]), 1)
            << "edge " << edge.first << "-" << edge.second;
    }
}

TEST(Rays, AtEdgesTargetsLieExactlyOnTheSharedEdges) {
    expect_exact_edge_targets(generate_triangles(call("closed_fan", {{"valence", 8}}), "/g"), false);
    expect_exact_edge_targets(generate_triangles(call("grid", {{"nx", 10}, {"ny", 6}}), "/g"), false);
    expect_exact_edge_targets(generate_triangles(call("subdivided_square", {{"triangles", 128}}), "/g"),
                              true);
}

TEST(Rays, AtPrimitivesAndVerticesHitTheirTargetsAtTOne) {
    const Mesh mesh = generate_triangles(call("closed_fan", {{"valence", 6}}), "/g");
    RayContext context = unit_context();
    context.target_mesh = &mesh;
    const auto prims = generate_rays(call("at_primitives", {{"distance", 3}}), context, "/r");
    ASSERT_EQ(prims.rays.size(), 6u);
    for (size_t t = 0; t < 6; ++t) {
        const Ray& ray = prims.rays[t];
        EXPECT_FLOAT_EQ(ray.origin[2], 3.0f);
        EXPECT_FLOAT_EQ(ray.direction[2], -3.0f);
        double centroid_x = 0;
        for (int k = 0; k < 3; ++k) centroid_x += mesh.positions[mesh.indices[3 * t + k]][0] / 3.0;
        EXPECT_NEAR(ray.origin[0] + ray.direction[0], centroid_x, 1e-6);
    }
    const auto vertices = generate_rays(call("at_vertices"), context, "/r");
    ASSERT_EQ(vertices.rays.size(), 7u);
    EXPECT_EQ(vertices.rays[0].origin[0], 0.0f);  // the fan centre, approached along +z
    EXPECT_EQ(vertices.rays[0].origin[1], 0.0f);
    const auto tilted =
        generate_rays(call("at_primitives", {{"angle_degrees", 30}, {"count", 12}}), context, "/r");
    ASSERT_EQ(tilted.rays.size(), 12u);  // cycles over the 6 targets
    const Ray& ray = tilted.rays[0];
    const double length =
        std::sqrt(double(ray.direction[0]) * ray.direction[0] + double(ray.direction[1]) * ray.direction[1] +
                  double(ray.direction[2]) * ray.direction[2]);
    EXPECT_NEAR(-ray.direction[2] / length, std::cos(pi / 6), 1e-6);
    EXPECT_EQ(tilted.rays[0].origin[0], tilted.rays[6].origin[0]);
}

TEST(Instances, GridAndScatterComposeWithThePrototype) {
    model::Case c = single_blas_case({triangle_geometry("g", call("closed_fan", {{"valence", 4}}))});
    model::InstanceGenerator generator;
    generator.call = call("grid", {{"count", 5}, {"spacing", 2}});
    generator.prototype.blas = "blas";
    generator.prototype.mask = 0x3;
    generator.prototype.transform = {2, 0, 0, 1, 0, 2, 0, 0, 0, 0, 2, 0};  // scale 2, move +1 in x
    c.tlas.instances.push_back(generator);
    model::Instance null_instance;
    c.tlas.instances.push_back(null_instance);
    const Scene scene = build_scene(c, ".");
    ASSERT_EQ(scene.tlas.instances.size(), 7u);
    EXPECT_EQ(scene.tlas.instances.back().blas, -1);
    // 5 instances on a 3x2 grid with spacing 2, centred: the first is at (-2, 0, -1).
    const Instance& first = scene.tlas.instances[1];
    EXPECT_EQ(first.blas, 0);
    EXPECT_EQ(first.mask, 0x3u);
    EXPECT_FLOAT_EQ(first.transform[0], 2.0f);
    EXPECT_FLOAT_EQ(first.transform[3], -2.0f + 1.0f);
    EXPECT_FLOAT_EQ(first.transform[11], -1.0f);
    EXPECT_EQ(error_pointer([&] {
                  model::Case bad = c;
                  std::get<model::Instance>(bad.tlas.instances[0]).blas = "missing";
                  build_scene(bad, ".");
              }),
              "/tlas/instances/0/blas");

    const auto scatter = generate_instance_transforms(
        call("scatter", {{"count", 100}, {"extent", 10}, {"min_scale", 0.5}, {"max_scale", 2}}), "/g");
    for (const auto& m : scatter) {
        EXPECT_EQ(m[7], 0.0f);  // y = 0
        const double scale = std::sqrt(double(m[0]) * m[0] + double(m[8]) * m[8]);
        EXPECT_GE(scale, 0.5 - 1e-6);
        EXPECT_LE(scale, 2.0 + 1e-6);
        EXPECT_FLOAT_EQ(float(scale), m[5]);
        EXPECT_LE(std::fabs(m[3]), 10.0f);
    }
}

TEST(Instances, FramesFollowTheMotion) {
    model::Case c = single_blas_case({triangle_geometry("g", call("closed_fan", {{"valence", 4}}))});
    std::get<model::Instance>(c.tlas.instances[0]).transform = {1, 0, 0, 3, 0, 1, 0, 0, 0, 0, 1, 0};
    c.tlas.frames.push_back(model::TlasFrame{call("orbit", {{"degrees", 90}}), {}});
    c.tlas.frames.push_back(model::TlasFrame{call("orbit", {{"degrees", 90}}), {}});
    c.tlas.frames.push_back(model::TlasFrame{call("jitter", {{"amount", 0.25}}), {}});
    const Scene scene = build_scene(c, ".");
    ASSERT_EQ(scene.tlas.frames.size(), 3u);
    // R_y(90) takes +x to -z; twice, to -x.
    EXPECT_NEAR(scene.tlas.frames[0][0].transform[11], -3.0f, 1e-6);
    EXPECT_NEAR(scene.tlas.frames[0][0].transform[3], 0.0f, 1e-6);
    EXPECT_NEAR(scene.tlas.frames[1][0].transform[3], -3.0f, 1e-6);
    const auto& before = scene.tlas.frames[1][0].transform;
    const auto& after = scene.tlas.frames[2][0].transform;
    for (int row = 0; row < 3; ++row) EXPECT_LE(std::fabs(after[row * 4 + 3] - before[row * 4 + 3]), 0.25f);
    EXPECT_NE(after, before);
}

TEST(Updates, DeformationsApplyToThePreviousStep) {
    model::Case c = single_blas_case({triangle_geometry("g", call("grid", {{"nx", 4}, {"ny", 4}}))});
    model::UpdateStep wave_step;
    wave_step.geometries.push_back({"g", call("wave", {{"amplitude", 0.5}, {"wavelength", 2}}), std::nullopt});
    c.blases[0].updates = {wave_step, wave_step};
    c.blases[0].build_flags |= model::build_flag::allow_update;
    const Scene scene = build_scene(c, ".");
    const Blas& blas = scene.blases[0];
    ASSERT_EQ(blas.updates.size(), 2u);
    const auto built = decode_triangle_vertices(blas.built.geometries[0]);
    const auto first = decode_triangle_vertices(blas.updates[0].geometries[0]);
    const auto second = decode_triangle_vertices(blas.updates[1].geometries[0]);
    for (size_t v = 0; v < built.size(); ++v) {
        const double angle = 2 * pi * (double(built[v][0]) + built[v][1]) / 2;
        const float z1 = float(built[v][2] + 0.5 * std::sin(angle + 1));
        EXPECT_NEAR(first[v][2], z1, 1e-6);
        EXPECT_NEAR(second[v][2], float(z1 + 0.5 * std::sin(angle + 2)), 1e-6);
        EXPECT_EQ(first[v][0], built[v][0]);
    }
    EXPECT_EQ(blas.updates[0].geometries[0].triangles.index_bytes,
              blas.built.geometries[0].triangles.index_bytes);
}

TEST(Updates, InlinePositionsAreCheckedForCountAndActivity) {
    model::InlineTriangles triangle{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}};
    model::Case c = single_blas_case({triangle_geometry("t", triangle)});
    model::UpdateStep step;
    step.geometries.push_back({"t", std::vector<model::Vec3>{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, std::nullopt});
    c.blases[0].updates = {step};
    const Scene scene = build_scene(c, ".");
    EXPECT_EQ(decode_triangle_vertices(scene.blases[0].updates[0].geometries[0])[2][2], 1.0f);

    model::Case wrong_count = c;
    std::get<std::vector<model::Vec3>>(wrong_count.blases[0].updates[0].geometries[0].change).pop_back();
    EXPECT_EQ(error_pointer([&] { build_scene(wrong_count, "."); }),
              "/blases/0/updates/0/geometries/0/positions");
    model::Case deactivating = c;
    std::get<std::vector<model::Vec3>>(deactivating.blases[0].updates[0].geometries[0].change)[0][0] = NAN;
    EXPECT_EQ(error_pointer([&] { build_scene(deactivating, "."); }),
              "/blases/0/updates/0/geometries/0/positions");
    model::Case foreign = c;
    foreign.blases[0].updates[0].geometries[0].geometry = "other";
    EXPECT_EQ(error_pointer([&] { build_scene(foreign, "."); }), "/blases/0/updates/0/geometries/0/geometry");
}

TEST(Instances, FrameChangesReplaceOnlyTheirFieldsAndLast) {
    model::Case c = single_blas_case({triangle_geometry("g", call("closed_fan", {{"valence", 4}}))});
    model::Blas other = c.blases[0];
    other.name = "other";
    c.blases.push_back(other);
    model::Instance inactive;
    inactive.blas = std::nullopt;
    c.tlas.instances.push_back(inactive);
    model::TlasFrame first;
    model::InstanceChange change;
    change.instance = 0;
    change.custom_index = 7;
    change.blas = "other";
    first.changes.push_back(change);
    model::TlasFrame second;
    model::InstanceChange mask;
    mask.instance = 0;
    mask.mask = 0x0F;
    mask.transform = model::Matrix3x4{1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 1, 0};
    second.changes.push_back(mask);
    c.tlas.frames = {first, second};
    const Scene scene = build_scene(c, ".");
    ASSERT_EQ(scene.tlas.frames.size(), 2u);
    EXPECT_EQ(scene.tlas.frames[0][0].custom_index, 7u);
    EXPECT_EQ(scene.tlas.frames[0][0].blas, 1);
    EXPECT_EQ(scene.tlas.frames[0][0].mask, 0xFFu);
    EXPECT_EQ(scene.tlas.frames[1][0].custom_index, 7u);  // kept from frame 1
    EXPECT_EQ(scene.tlas.frames[1][0].blas, 1);
    EXPECT_EQ(scene.tlas.frames[1][0].mask, 0x0Fu);
    EXPECT_EQ(scene.tlas.frames[1][0].transform[3], 2.0f);
    EXPECT_EQ(scene.tlas.frames[1][1].blas, -1);
    EXPECT_EQ(scene.tlas.instances[0].custom_index, 0u);  // frame 0 untouched

    model::Case missing = c;
    missing.tlas.frames[1].changes[0].instance = 2;
    EXPECT_EQ(error_pointer([&] { build_scene(missing, "."); }), "/tlas/frames/1/instances/0/instance");
    model::Case activating = c;
    activating.tlas.frames[0].changes[0].instance = 1;
    EXPECT_EQ(error_pointer([&] { build_scene(activating, "."); }), "/tlas/frames/0/instances/0/blas");
}

TEST(Updates, GeometryTransformValuesChangeButNeverAppear) {
    model::InlineTriangles triangle{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}};
    model::Geometry g = triangle_geometry("t", triangle);
    testing::triangles_of(g).transform = model::Matrix3x4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    model::Case c = single_blas_case({g});
    c.blases[0].build_flags |= model::build_flag::allow_update;
    model::UpdateStep step;
    model::GeometryUpdate only_transform{"t", std::vector<model::Vec3>{}, std::nullopt};
    only_transform.transform = model::Matrix3x4{1, 0, 0, 5, 0, 1, 0, 0, 0, 0, 1, 0};
    step.geometries.push_back(only_transform);
    c.blases[0].updates = {step, step};
    const Scene scene = build_scene(c, ".");
    const auto& updated = scene.blases[0].updates[0].geometries[0];
    ASSERT_TRUE(decode_transform(updated));
    EXPECT_EQ((*decode_transform(updated))[3], 5.0f);
    EXPECT_EQ(decode_triangle_vertices(updated), decode_triangle_vertices(scene.blases[0].built.geometries[0]));
    EXPECT_EQ(updated.triangles.index_bytes, scene.blases[0].built.geometries[0].triangles.index_bytes);
    EXPECT_EQ((*decode_transform(scene.blases[0].built.geometries[0]))[3], 0.0f);

    model::Case untransformed = single_blas_case({triangle_geometry("t", triangle)});
    untransformed.blases[0].updates = {step};
    EXPECT_EQ(error_pointer([&] { build_scene(untransformed, "."); }), "/blases/0/updates/0/geometries/0/transform");
}

TEST(SceneTotals, CountsAndLaunchSizes) {
    model::Geometry boxes;
    boxes.name = "boxes";
    boxes.data = model::AabbGeometry{call("box_grid", {{"nx", 2}, {"ny", 3}}), model::AabbShape::sphere, 32};
    model::Case c = single_blas_case({triangle_geometry("grid", call("grid", {{"nx", 3}, {"ny", 3}}))});
    c.geometries.push_back(boxes);
    model::Blas procedural;
    procedural.name = "procedural";
    procedural.geometries = {"boxes"};
    c.blases.push_back(procedural);
    model::RayBatch camera;
    camera.name = "camera";
    camera.rays = call("camera", {{"width", 8}, {"height", 4}});
    model::RayBatch list;
    list.name = "list";
    list.rays = std::vector<model::Ray>(5);
    c.ray_batches = {camera, list};
    const Scene scene = build_scene(c, ".");
    EXPECT_TRUE(scene.has_triangles);
    EXPECT_TRUE(scene.has_aabbs);
    EXPECT_EQ(scene.total_triangles, 18u);
    EXPECT_EQ(scene.total_aabbs, 6u);
    EXPECT_EQ(scene.batches[0].launch_width, 8u);
    EXPECT_EQ(scene.batches[0].launch_height, 4u);
    EXPECT_EQ(scene.batches[0].rays.size(), 32u);
    EXPECT_EQ(scene.batches[1].launch_width, 5u);
    EXPECT_EQ(scene.batches[1].launch_height, 1u);
    EXPECT_EQ(scene.blases[1].built.geometries[0].aabbs.shape, model::AabbShape::sphere);

    model::Case invalid_ray = c;
    std::get<std::vector<model::Ray>>(invalid_ray.ray_batches[1].rays)[3].direction = {0, 0, 0};
    EXPECT_EQ(error_pointer([&] { build_scene(invalid_ray, "."); }), "/ray_batches/1/rays/3");
}

TEST(ContentHash, StableAndSensitive) {
    model::Case c = single_blas_case({triangle_geometry("g", call("soup", {{"count", 100}}))});
    model::RayBatch batch;
    batch.name = "rays";
    batch.rays = call("random", {{"count", 64}});
    c.ray_batches.push_back(batch);
    const Scene a = build_scene(c, ".");
    const Scene b = build_scene(c, ".");
    EXPECT_NE(a.blases[0].content_hash, io::Digest{});
    EXPECT_EQ(a.blases[0].content_hash, b.blases[0].content_hash);
    EXPECT_EQ(a.batches[0].content_hash, b.batches[0].content_hash);

    auto blas_hash = [](model::Case changed) { return build_scene(changed, ".").blases[0].content_hash; };
    auto batch_hash = [](model::Case changed) { return build_scene(changed, ".").batches[0].content_hash; };
    model::Case other_seed = c;
    std::get<model::GeneratorCall>(testing::triangles_of(other_seed.geometries[0]).source).seed = 2;
    EXPECT_NE(blas_hash(other_seed), a.blases[0].content_hash);
    model::Case other_flags = c;
    other_flags.geometries[0].flags = model::geometry_flag::opaque;
    EXPECT_NE(blas_hash(other_flags), a.blases[0].content_hash);
    model::Case other_build = c;
    other_build.blases[0].build_flags = model::build_flag::prefer_fast_build;
    EXPECT_NE(blas_hash(other_build), a.blases[0].content_hash);
    model::Case other_count = c;
    other_count.geometries[0].range.primitive_count = 99;
    EXPECT_NE(blas_hash(other_count), a.blases[0].content_hash);
    model::Case renamed = c;
    renamed.blases[0].name = "renamed";  // names are not content
    std::get<model::Instance>(renamed.tlas.instances[0]).blas = "renamed";
    EXPECT_EQ(blas_hash(renamed), a.blases[0].content_hash);
    model::Case other_mask = c;
    other_mask.ray_batches[0].cull_mask = 0x1;
    EXPECT_NE(batch_hash(other_mask), a.batches[0].content_hash);
    model::Case other_rays = c;
    std::get<model::GeneratorCall>(other_rays.ray_batches[0].rays).seed = 5;
    EXPECT_NE(batch_hash(other_rays), a.batches[0].content_hash);
}

}  // namespace
}  // namespace asb::scene
