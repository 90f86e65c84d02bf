// Speed of the statistics on realistic sizes (200 samples, the baseline cap).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "measure/repeat.hpp"
#include "measure/statistics.hpp"

namespace {

std::vector<double> lognormal(uint64_t seed, size_t count) {
    std::mt19937_64 generator(seed);
    std::lognormal_distribution<double> distribution(std::log(1e-3), 0.1);
    std::vector<double> samples(count);
    for (double& sample : samples) sample = distribution(generator);
    return samples;
}

void summarize_samples(benchmark::State& state) {
    std::vector<double> samples = lognormal(1, static_cast<size_t>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(asb::measure::summarize(samples));
}
BENCHMARK(summarize_samples)->Arg(20)->Arg(200)->Arg(2000);

void compare_two_timings(benchmark::State& state) {
    size_t n = static_cast<size_t>(state.range(0));
    asb::measure::TimingStats baseline = asb::measure::summarize(lognormal(1, n));
    asb::measure::TimingStats current = asb::measure::summarize(lognormal(2, n));
    for (auto _ : state) benchmark::DoNotOptimize(asb::measure::compare_timings(baseline, current));
}
BENCHMARK(compare_two_timings)->Arg(20)->Arg(200);

// Controller overhead per repetition (a synthetic operation that costs nothing).
void adaptive_controller(benchmark::State& state) {
    std::mt19937_64 generator(3);
    std::lognormal_distribution<double> distribution(std::log(1e-3), 0.5);
    asb::measure::RepeatOptions options;
    options.time_budget_seconds = 1e9;
    options.target_relative_error = 0;
    options.max_repetitions = static_cast<uint32_t>(state.range(0));
    options.max_repetitions_per_submission = 1;
    for (auto _ : state) {
        auto stats = asb::measure::measure_steady(
            [&](uint32_t count) {
                asb::measure::Submission s;
                for (uint32_t i = 0; i < count; ++i) s.device_seconds.push_back(distribution(generator));
                s.cpu_wall_seconds = s.device_seconds.front();
                return s;
            },
            options);
        benchmark::DoNotOptimize(stats);
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(adaptive_controller)->Arg(200)->Arg(1000);

}  // namespace

BENCHMARK_MAIN();
