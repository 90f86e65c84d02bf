// at_edges and at_vertices sampling (issue 22): distinct seeded points per edge, exact where fp32
// holds them and counted otherwise, both sides of the surface, a range of angles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <tuple>

#include "scene/generators.hpp"
#include "scene_test_support.hpp"

namespace asb::scene {
namespace {

using testing::call;

RayContext context_for(const Mesh& mesh) {
    RayContext context;
    context.world_bounds.add(-1, -1, -1);
    context.world_bounds.add(1, 1, 1);
    context.target_mesh = &mesh;
    return context;
}

std::array<double, 3> target_of(const Ray& ray) {
    return {double{ray.origin[0]} + ray.direction[0], double{ray.origin[1]} + ray.direction[1],
            double{ray.origin[2]} + ray.direction[2]};
}

// One axis-aligned edge of length 1 shared by two triangles in z = 0, and a diagonal one.
Mesh two_triangles() {
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    mesh.indices = {0, 1, 2, 0, 2, 3};  // edge 0-2 is the diagonal, shared
    return mesh;
}

TEST(AimedSampling, EdgePointsAreDistinctAndExactOnAxisAlignedEdges) {
    const Mesh mesh = two_triangles();
    const auto generated = generate_rays(call("at_edges", {{"points", 8}}), context_for(mesh), "/r");
    ASSERT_EQ(generated.rays.size(), 5u * 8u);  // 5 distinct edges, 8 points each
    std::set<std::tuple<double, double, double>> targets;
    uint64_t off_axis_edges = 0;
    for (const Ray& ray : generated.rays) {
        const auto p = target_of(ray);
        EXPECT_EQ(p[2], 0.0);
        targets.insert({p[0], p[1], p[2]});
        const bool on_axis_edge = ((p[0] == 0 || p[0] == 1) && p[1] > 0 && p[1] < 1) ||
                                  ((p[1] == 0 || p[1] == 1) && p[0] > 0 && p[0] < 1);
        if (!on_axis_edge) ++off_axis_edges;
    }
    EXPECT_EQ(targets.size(), generated.rays.size());  // no point repeats
    EXPECT_EQ(off_axis_edges, 8u);                     // the diagonal's
    // On the diagonal x == y is exact only where both round alike: the midpoint is, seeded
    // points mostly are too (x and y are the same double); those not exact are counted.
    uint64_t off_diagonal = 0;
    for (const Ray& ray : generated.rays) {
        const auto p = target_of(ray);
        const bool on_axis = p[0] == 0 || p[0] == 1 || p[1] == 0 || p[1] == 1;
        if (!on_axis && p[0] != p[1]) ++off_diagonal;
    }
    EXPECT_EQ(off_diagonal, generated.inexact_targets);
}

TEST(AimedSampling, InexactEdgePointsAreTheNearestFp32PointsAndCounted) {
    // An edge from (0, 0, 0) to (1, 3, 0): 1/3 of a step along it is no fp32 point.
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 3, 0}, {-1, 1, 0}};
    mesh.indices = {0, 1, 2};
    const auto generated = generate_rays(call("at_edges", {{"points", 16}}), context_for(mesh), "/r");
    ASSERT_EQ(generated.rays.size(), 48u);
    EXPECT_GT(generated.inexact_targets, 0u);
    EXPECT_LT(generated.inexact_targets, 48u);  // each midpoint is exact
    uint64_t off_edge = 0;
    for (const Ray& ray : generated.rays) {
        const auto p = target_of(ray);
        // Distance from the line through the edge the point was taken from (any of the three).
        double nearest = 1e30;
        for (int e = 0; e < 3; ++e) {
            const auto& a = mesh.positions[e];
            const auto& b = mesh.positions[(e + 1) % 3];
            const double dx = double{b[0]} - a[0], dy = double{b[1]} - a[1];
            const double cross = dx * (p[1] - a[1]) - dy * (p[0] - a[0]);
            nearest = std::min(nearest, std::abs(cross) / std::hypot(dx, dy));
        }
        EXPECT_LT(nearest, 4e-7);  // within an fp32 ulp or so of the edge
        if (nearest > 0) ++off_edge;
    }
    EXPECT_EQ(off_edge, generated.inexact_targets);
}

TEST(AimedSampling, BothSidesAndAngleRange) {
    const Mesh mesh = two_triangles();  // normal +z
    const auto generated = generate_rays(
        call("at_edges", {{"points", 4}, {"both_sides", 1}, {"angle_degrees", 10}, {"angle_max_degrees", 80}}),
        context_for(mesh), "/r");
    ASSERT_EQ(generated.rays.size(), 20u);
    int above = 0, below = 0;
    double smallest = 90, largest = 0;
    for (const Ray& ray : generated.rays) {
        (ray.origin[2] > 0 ? above : below) += 1;
        const double length = std::sqrt(double{ray.direction[0]} * ray.direction[0] +
                                        double{ray.direction[1]} * ray.direction[1] +
                                        double{ray.direction[2]} * ray.direction[2]);
        const double degrees = std::acos(std::abs(ray.direction[2]) / length) * 180 / 3.14159265358979;
        smallest = std::min(smallest, degrees);
        largest = std::max(largest, degrees);
        EXPECT_GE(degrees, 10 - 1e-3);
        EXPECT_LE(degrees, 80 + 1e-3);
    }
    EXPECT_EQ(above, 10);
    EXPECT_EQ(below, 10);
    EXPECT_GT(largest - smallest, 20);  // spread over the range, not one angle
    // Seeded: the same call gives the same rays, another seed others.
    const auto again = generate_rays(
        call("at_edges", {{"points", 4}, {"both_sides", 1}, {"angle_degrees", 10}, {"angle_max_degrees", 80}}),
        context_for(mesh), "/r");
    EXPECT_EQ(0, std::memcmp(again.rays.data(), generated.rays.data(), sizeof(Ray) * generated.rays.size()));
}

TEST(AimedSampling, VertexDirectionsAreDistinctAndNeedSomethingToTellThemApart) {
    const Mesh mesh = two_triangles();
    const auto generated = generate_rays(call("at_vertices", {{"points", 3}, {"angle_max_degrees", 60}}),
                                         context_for(mesh), "/r");
    ASSERT_EQ(generated.rays.size(), 12u);
    std::set<std::tuple<float, float, float>> origins;
    for (const Ray& ray : generated.rays) origins.insert({ray.origin[0], ray.origin[1], ray.origin[2]});
    EXPECT_EQ(origins.size(), 12u);
    EXPECT_EQ(generated.inexact_targets, 0u);  // vertices are always exact
    EXPECT_THROW(generate_rays(call("at_vertices", {{"points", 3}}), context_for(mesh), "/r"), SceneError);
    EXPECT_EQ(generate_rays(call("at_vertices", {{"points", 2}, {"both_sides", 1}}), context_for(mesh), "/r")
                  .rays.size(),
              8u);
    EXPECT_THROW(generate_rays(call("at_edges", {{"angle_degrees", 30}, {"angle_max_degrees", 20}}),
                               context_for(mesh), "/r"),
                 SceneError);
}

}  // namespace
}  // namespace asb::scene
