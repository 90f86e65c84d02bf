// How long the report stage takes for a large run: writing and reading results.json and the page.
#include <benchmark/benchmark.h>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace {

asb::result::RunResult large_run(std::size_t cases) {
    const auto template_run = asb::report::testing::make_full_run();
    asb::result::RunResult run = template_run;
    run.cases.clear();
    for (std::size_t i = 0; i < cases; ++i) {
        auto case_result = template_run.cases[1];
        case_result.name = "case_" + std::to_string(i);
        run.cases.push_back(std::move(case_result));
    }
    return run;
}

void results_json_write(benchmark::State& state) {
    const auto run = large_run(static_cast<std::size_t>(state.range(0)));
    std::size_t bytes = 0;
    for (auto _ : state) {
        const auto text = asb::report::results_to_json(run);
        bytes = text.size();
        benchmark::DoNotOptimize(text.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(bytes * state.iterations()));
}
BENCHMARK(results_json_write)->Arg(1000);

void results_json_read(benchmark::State& state) {
    const auto text = asb::report::results_to_json(large_run(static_cast<std::size_t>(state.range(0))));
    for (auto _ : state) benchmark::DoNotOptimize(asb::report::results_from_json(text, "bench").cases.size());
    state.SetBytesProcessed(static_cast<int64_t>(text.size() * state.iterations()));
}
BENCHMARK(results_json_read)->Arg(1000);

void report_page(benchmark::State& state) {
    const auto run = large_run(static_cast<std::size_t>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(asb::report::report_html({run, run}).size());
}
BENCHMARK(report_page)->Arg(1000);

}  // namespace

BENCHMARK_MAIN();
