// Reference tracing throughput (Mrays/s) on an in-order grid: rays shot straight down at a
// regular n x n grid of quads (2 n^2 triangles). grid_1M: 708 x 708 quads (1,002,528 triangles)
// and 1M rays; grid_small: 50 x 50 quads and 64K rays. Select with --benchmark_filter=grid_1M.
// runner_path_grid_200k: what the runner does for cases/perf/grid_200k.json (316 x 316 quads, a
// 1024 x 1024 orthographic batch, a sample of 65,536 rays); runner_path_grid_1M: for
// cases/perf/grid_1m.json (708 x 708 quads, the same batch, every ray checked).
#include <benchmark/benchmark.h>

#include "reference/reference.hpp"
#include "scene_builders.hpp"

namespace {

using namespace asb;

struct GridCase {
    scene::Scene scene;
    scene::RayBatch rays;
};

GridCase make_case(uint32_t quads, uint32_t rays_per_side) {
    GridCase c;
    c.scene = testing::make_scene({{testing::grid(quads, quads, 100.0f, 0.0f)}}, {testing::instance(0)});
    std::vector<scene::Ray> rays;
    rays.reserve(size_t{rays_per_side} * rays_per_side);
    for (uint32_t y = 0; y < rays_per_side; ++y)
        for (uint32_t x = 0; x < rays_per_side; ++x) {
            const float px = 100.0f * (static_cast<float>(x) + 0.37f) / static_cast<float>(rays_per_side);
            const float py = 100.0f * (static_cast<float>(y) + 0.61f) / static_cast<float>(rays_per_side);
            rays.push_back(testing::ray({px, py, 10.0f}, {0.01f, -0.02f, -1.0f}, 0.0f, 1000.0f));
        }
    c.rays = testing::batch(std::move(rays));
    c.rays.launch_width = rays_per_side;
    c.rays.launch_height = rays_per_side;
    return c;
}

void run(benchmark::State& state, uint32_t quads, uint32_t rays_per_side) {
    const GridCase c = make_case(quads, rays_per_side);
    const reference::ReferenceScene ref(reference::initial_state(c.scene));
    reference::TraceOptions opt;
    uint64_t hits = 0;
    for (auto _ : state) {
        const auto expected = ref.trace(c.rays, opt);
        hits = 0;
        for (const auto& r : expected.rays) hits += r.miss_allowed ? 0 : 1;
        benchmark::DoNotOptimize(hits);
    }
    state.counters["triangles"] = static_cast<double>(ref.active_primitive_count());
    state.counters["certain_hits"] = static_cast<double>(hits);
    state.counters["Mrays/s"] = benchmark::Counter(static_cast<double>(c.rays.rays.size()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

void build(benchmark::State& state, uint32_t quads) {
    const GridCase c = make_case(quads, 1);
    for (auto _ : state) {
        const reference::ReferenceScene ref(reference::initial_state(c.scene));
        benchmark::DoNotOptimize(ref.active_primitive_count());
    }
    state.counters["Mtris/s"] =
        benchmark::Counter(2.0 * quads * quads * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// The same build over the storage of the last one (ReferenceScene::rebuild), as the runner's
// timed reference repetitions do: beside `build`, the cost of fresh memory.
void rebuild(benchmark::State& state, uint32_t quads) {
    const GridCase c = make_case(quads, 1);
    const reference::SceneState scene_state = reference::initial_state(c.scene);
    reference::ReferenceScene ref(scene_state);
    for (auto _ : state) {
        ref.rebuild(scene_state);
        benchmark::DoNotOptimize(ref.active_primitive_count());
    }
    state.counters["Mtris/s"] =
        benchmark::Counter(2.0 * quads * quads * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// An orthographic batch straight down (-z) over the square [0, size]^2, pixel centres.
scene::RayBatch ortho_batch(uint32_t side, float size, float z) {
    std::vector<scene::Ray> rays;
    rays.reserve(size_t{side} * side);
    for (uint32_t y = 0; y < side; ++y)
        for (uint32_t x = 0; x < side; ++x) {
            const float px = size * (static_cast<float>(x) + 0.5f) / static_cast<float>(side);
            const float py = size * (static_cast<float>(y) + 0.5f) / static_cast<float>(side);
            rays.push_back(testing::ray({px, py, z}, {0.0f, 0.0f, -1.0f}, 0.0f, 1e30f));
        }
    scene::RayBatch b = testing::batch(std::move(rays));
    b.launch_width = side;
    b.launch_height = side;
    return b;
}

// What the runner does for a perf grid case: content key, scene build, trace (of a sample when
// `sample` is non-zero) and serialization, all timed (reported per checked ray).
void runner_path(benchmark::State& state, uint32_t quads, uint32_t sample) {
    const scene::Scene s =
        testing::make_scene({{testing::grid(quads, quads, 10.0f, 0.0f)}}, {testing::instance(0)});
    const scene::RayBatch rays = ortho_batch(1024, 10.0f, 8.0f);
    reference::TraceOptions opt;
    if (sample) opt.sample = sample;
    const reference::SceneState scene_state = reference::initial_state(s);
    size_t bytes = 0;
    for (auto _ : state) {
        const io::Digest key = reference::content_key(scene_state, rays, opt);
        const reference::ReferenceScene ref(scene_state);
        auto expected = ref.trace(rays, opt);
        expected.content_key = key;
        bytes = reference::to_bytes(expected).size();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["cache_bytes"] = static_cast<double>(bytes);
    state.counters["Mrays/s"] =
        benchmark::Counter(static_cast<double>(sample ? sample : rays.rays.size()) * 1e-6,
                           benchmark::Counter::kIsIterationInvariantRate);
}

void BM_runner_path_grid_200k(benchmark::State& s) {
    runner_path(s, 316, 65536);
}
void BM_runner_path_grid_1M(benchmark::State& s) {
    runner_path(s, 708, 0);
}

void BM_trace_grid_small(benchmark::State& s) {
    run(s, 50, 256);
}
void BM_trace_grid_1M(benchmark::State& s) {
    run(s, 708, 1000);
}
void BM_build_grid_small(benchmark::State& s) {
    build(s, 50);
}
void BM_build_grid_1M(benchmark::State& s) {
    build(s, 708);
}
void BM_rebuild_grid_1M(benchmark::State& s) {
    rebuild(s, 708);
}

}  // namespace

BENCHMARK(BM_trace_grid_small)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_trace_grid_1M)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_build_grid_small)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_build_grid_1M)->Unit(benchmark::kMillisecond)->Iterations(4)->UseRealTime();
BENCHMARK(BM_rebuild_grid_1M)->Unit(benchmark::kMillisecond)->Iterations(4)->UseRealTime();
BENCHMARK(BM_runner_path_grid_200k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_runner_path_grid_1M)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK_MAIN();
