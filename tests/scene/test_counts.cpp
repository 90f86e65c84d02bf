// count_case against the scene itself: for every generator the counts made from the model alone
// (before anything is generated) must equal what build_scene generates, so that the memory
// estimate built on them cannot drift from the generators.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/counts.hpp"
#include "scene_test_support.hpp"

namespace asb::scene {
namespace {

using testing::call;
using testing::single_blas_case;
using testing::triangle_geometry;

struct Generated {
    uint64_t triangles = 0, vertices = 0, aabbs = 0, rays = 0;
};

Generated generated(const model::Case& c) {
    const Scene s = build_scene(c, ".");
    Generated g;
    for (const auto& blas : s.blases)
        for (const auto& geometry : blas.built.geometries)
            if (geometry.is_triangles) g.vertices += geometry.triangles.vertex_count;
    g.triangles = s.total_triangles;
    g.aabbs = s.total_aabbs;
    for (const auto& batch : s.batches) g.rays += batch.rays.size();
    return g;
}

TEST(CountCase, EveryTriangleGeneratorIsCountedAsItGenerates) {
    const std::vector<model::GeneratorCall> calls = {
        call("grid", {{"nx", 7}, {"ny", 3}}),
        call("icosphere", {{"subdivisions", 3}}),
        call("soup", {{"count", 41}}),
        call("closed_fan", {{"valence", 9}}),
        call("subdivided_square", {{"triangles", 37}}),  // rounded down to 36
        call("degenerate_mix", {{"count", 2}}),
    };
    for (const auto& generator : calls) {
        const auto c = single_blas_case({triangle_geometry("g", generator)});
        const auto counts = count_case(c, ".");
        const auto actual = generated(c);
        EXPECT_EQ(counts.triangles, actual.triangles) << generator.kind;
        EXPECT_EQ(counts.vertices, actual.vertices) << generator.kind;
        EXPECT_EQ(counts.blas_primitives, actual.triangles) << generator.kind;
        EXPECT_GE(counts.geometry_bytes, 12 * actual.vertices) << generator.kind;
    }
}

TEST(CountCase, AabbsInstancesAndRaysAsGenerated) {
    model::Geometry boxes;
    boxes.name = "boxes";
    model::AabbGeometry a;
    a.source = call("box_grid", {{"nx", 5}, {"ny", 6}});
    boxes.data = a;
    auto c = single_blas_case({boxes});
    model::RayBatch camera, random, listed;
    camera.name = "camera";
    camera.rays = call("camera", {{"width", 9}, {"height", 4}});
    random.name = "random";
    random.rays = call("random", {{"count", 77}});
    listed.name = "listed";
    listed.rays = std::vector<model::Ray>(5);
    c.ray_batches = {camera, random, listed};
    model::InstanceGenerator instances;
    instances.call = call("grid", {{"count", 12}});
    instances.prototype.blas = "blas";
    c.tlas.instances.push_back(instances);

    const auto counts = count_case(c, ".");
    const auto actual = generated(c);
    EXPECT_EQ(counts.aabbs, actual.aabbs);
    EXPECT_EQ(counts.rays, actual.rays);
    EXPECT_EQ(counts.instances, 13u);  // the case's own instance and the twelve generated
}

TEST(CountCase, AimedRaysAreCountedAtLeastAsGenerated) {
    for (const char* kind : {"at_primitives", "at_vertices", "at_edges"}) {
        auto c = single_blas_case({triangle_geometry("g", call("grid", {{"nx", 4}, {"ny", 4}}))});
        model::RayBatch batch;
        batch.name = "aimed";
        batch.rays = call(kind);
        c.ray_batches = {batch};
        const auto counts = count_case(c, ".");
        const auto actual = generated(c);
        EXPECT_GE(counts.rays, actual.rays) << kind;
        EXPECT_LE(counts.rays, 3 * actual.rays) << kind;
    }
}

TEST(CountCase, TheLargestGridIsCountedWithoutGeneratingIt) {
    // 16384 x 16384 quads: generating them would take tens of GiB; counting takes nothing.
    const auto c = single_blas_case({triangle_geometry("g", call("grid", {{"nx", 16384}, {"ny", 16384}}))});
    const auto counts = count_case(c, ".");
    EXPECT_EQ(counts.triangles, 2ull * 16384 * 16384);
    EXPECT_EQ(counts.vertices, 16385ull * 16385);
}

TEST(CountCase, AMeshFileIsCountedFromItsSize) {
    const auto dir = std::filesystem::temp_directory_path() / "asbench_test_counts";
    std::filesystem::create_directories(dir);
    { std::ofstream(dir / "m.obj") << std::string(1200, '#') << "\n"; }
    model::MeshFile file;
    file.path = "m.obj";
    const auto c = single_blas_case({triangle_geometry("g", file)});
    const auto counts = count_case(c, dir);
    EXPECT_EQ(counts.mesh_file_bytes, 1201u);
    EXPECT_EQ(counts.triangles, 1201u / mesh_file_bytes_per_triangle);
    std::filesystem::remove_all(dir);
    // Absent: nothing to count (the scene reports the missing file).
    EXPECT_EQ(count_case(c, dir).triangles, 0u);
}

TEST(CountCase, ABadGeneratorCountsNothingAndLeavesTheErrorToTheScene) {
    const auto c = single_blas_case({triangle_geometry("g", call("no_such_generator"))});
    EXPECT_EQ(count_case(c, ".").triangles, 0u);
    EXPECT_THROW(build_scene(c, "."), SceneError);
}

}  // namespace
}  // namespace asb::scene
