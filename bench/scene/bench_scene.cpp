// Scene-stage speed: generating and encoding a 1M-triangle grid, and a 1M-ray camera batch,
// through build_scene() (generation, layout, hashing). Run a Release build.
#include <benchmark/benchmark.h>

#include "model/case_model.hpp"
#include "scene/scene.hpp"

namespace {

using namespace asb;

model::Case grid_case(double cells_x, double cells_y) {
    model::Case c;
    c.name = "bench_grid";
    model::Geometry geometry;
    geometry.name = "grid";
    model::TriangleGeometry triangles;
    triangles.source = model::GeneratorCall{"grid", {{"nx", cells_x}, {"ny", cells_y}}, 1, {}};
    geometry.data = triangles;
    c.geometries.push_back(geometry);
    model::Blas blas;
    blas.name = "blas";
    blas.geometries = {"grid"};
    c.blases.push_back(blas);
    model::Instance instance;
    instance.blas = "blas";
    c.tlas.instances.push_back(instance);
    return c;
}

// 1024 x 512 cells: 1,048,576 triangles, 525,825 vertices.
void BM_Grid1MTriangles(benchmark::State& state) {
    const model::Case c = grid_case(1024, 512);
    for (auto _ : state) {
        scene::Scene scene = scene::build_scene(c, ".");
        benchmark::DoNotOptimize(scene.blases[0].content_hash);
    }
    state.SetItemsProcessed(state.iterations() * 1024 * 512 * 2);
}
BENCHMARK(BM_Grid1MTriangles)->Unit(benchmark::kMillisecond);

// A 1024 x 1024 camera over a small grid: 1,048,576 rays.
void BM_Camera1MRays(benchmark::State& state) {
    model::Case c = grid_case(8, 8);
    model::RayBatch batch;
    batch.name = "camera";
    batch.rays = model::GeneratorCall{"camera", {{"width", 1024}, {"height", 1024}}, 1, {}};
    c.ray_batches.push_back(batch);
    for (auto _ : state) {
        scene::Scene scene = scene::build_scene(c, ".");
        benchmark::DoNotOptimize(scene.batches[0].content_hash);
    }
    state.SetItemsProcessed(state.iterations() * 1024 * 1024);
}
BENCHMARK(BM_Camera1MRays)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
