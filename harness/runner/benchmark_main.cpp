// asbench_benchmark: every timed metric of the perf cases as a Google Benchmark, with manual
// time from the GPU timestamps, so Google Benchmark's flags and tools (compare.py) apply:
//   asbench_benchmark [--cases DIR|FILE]... [--tier perf] [--device SEL] [--benchmark_* ...]
// A benchmark "<case>/<metric>" runs the whole case (builds, probes, comparison) and loops only
// over the named metric; its other metrics are measured once.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "measure/statistics.hpp"
#include "model/case_files.hpp"
#include "model/case_loader.hpp"
#include "runner/case_runner.hpp"
#include "runner/device_pool.hpp"

#ifndef ASBENCH_DEFAULT_SPIRV_DIR
#define ASBENCH_DEFAULT_SPIRV_DIR ""
#endif
#ifndef ASBENCH_DEFAULT_SOURCE_DIR
#define ASBENCH_DEFAULT_SOURCE_DIR ""
#endif

namespace fs = std::filesystem;
using namespace asb;

namespace {

std::vector<fs::path> case_files(const std::vector<std::string>& inputs) {
    std::vector<fs::path> out;
    for (const auto& in : inputs) {
        auto found = fs::is_directory(in) ? model::discover_case_files(in) : std::vector<fs::path>{in};
        out.insert(out.end(), found.begin(), found.end());
    }
    return out;
}

// The number of items a metric processes: primitives of a BLAS, instances, or rays of a batch
// (traced by the device, or by the CPU reference).
double items_of(const runner::CaseResult& r, const std::string& metric) {
    auto colon = metric.find(':');
    std::string kind = metric.substr(0, colon),
                what = colon == std::string::npos ? "" : metric.substr(colon + 1);
    for (const auto& b : r.builds)
        if ((kind == "blas_build" && b.structure == what && b.operation == "build") ||
            (kind == "tlas_build" && b.structure == "tlas" && b.operation == "build"))
            return static_cast<double>(b.primitive_count);
    for (const auto& b : r.batches) {
        if (kind == "trace" && b.batch == what) return static_cast<double>(b.rays);
        if (kind == "reference" && b.batch == what) return static_cast<double>(b.rays_checked);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    std::vector<std::string> inputs;
    std::string tier = "perf", device;
    for (int i = 1; i < argc; ++i) {
        auto value = [&](const char* flag) -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "asbench_benchmark: %s needs a value\n", flag);
                std::exit(2);
            }
            return argv[++i];
        };
        if (!std::strcmp(argv[i], "--cases"))
            inputs.emplace_back(value("--cases"));
        else if (!std::strcmp(argv[i], "--tier"))
            tier = value("--tier");
        else if (!std::strcmp(argv[i], "--device"))
            device = value("--device");
        else {
            std::fprintf(stderr, "asbench_benchmark: unknown argument %s (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (inputs.empty()) inputs.push_back((fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "cases").string());

    std::vector<std::pair<fs::path, model::Case>> cases;
    int bad = 0;
    for (const auto& f : case_files(inputs)) {
        auto loaded = model::load_case_file(f);
        if (!loaded.errors.empty()) {
            for (const auto& d : loaded.errors)
                std::fprintf(stderr, "%s\n", model::format_diagnostic(d).c_str());
            ++bad;
            continue;
        }
        if (tier == "all" || model::to_string(loaded.value->tier) == tier)
            cases.emplace_back(f, std::move(*loaded.value));
    }
    if (bad) return 2;

    std::unique_ptr<runner::DevicePool> pool;
    try {
        const char* spirv = std::getenv("ASBENCH_SPIRV_DIR");
        pool = std::make_unique<runner::DevicePool>(
            false, device, ".cache/asbench", spirv ? fs::path(spirv) : fs::path(ASBENCH_DEFAULT_SPIRV_DIR));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench_benchmark: %s\n", e.what());
        return 3;
    }

    for (const auto& [path, c] : cases) {
        for (const auto& metric : runner::timed_metric_names(c)) {
            const fs::path case_path = path;
            const model::Case* case_model = &c;
            benchmark::RegisterBenchmark(
                (c.name + "/" + metric).c_str(),
                [&pool, case_path, case_model, metric](benchmark::State& state) {
                    runner::RunOptions options;
                    options.cache_dir = ".cache/asbench";
                    options.measure = [&](const std::string& name,
                                          const std::function<measure::Sample()>& once) {
                        if (name != metric) return measure::summarize({once().device_seconds});
                        std::vector<double> samples;
                        once();  // warm-up
                        for (auto _ : state) {
                            double t = once().device_seconds;
                            state.SetIterationTime(t);
                            samples.push_back(t);
                        }
                        return measure::summarize(std::move(samples));
                    };
                    auto result = runner::run_case(*case_model, case_path, *pool, options);
                    if (result.verdict != runner::Verdict::passed) {
                        state.SkipWithError(
                            (std::string(runner::to_string(result.verdict)) + ": " + result.reason).c_str());
                        return;
                    }
                    state.SetItemsProcessed(static_cast<int64_t>(items_of(result, metric) *
                                                                 static_cast<double>(state.iterations())));
                })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond);
        }
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
