// asbench_benchmark: every timed metric of the perf cases as a Google Benchmark, with manual
// time from the GPU timestamps, so Google Benchmark's flags and tools (compare.py) apply:
//   asbench_benchmark [--cases DIR|FILE]... [--tier perf] [--device SEL] [--plain-loop N]
//                     [--warmup-seconds S] [--iterations N] [--benchmark_* ...]
// A benchmark "<case>/<metric>" runs the whole case (builds, probes, comparison) and loops only
// over the named metric (in the steady state, as asbench run measures it, or with --plain-loop N
// as plain loops of N repetitions with two timestamps each); its other metrics are measured once.
// Exit 2 when nothing matches.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "measure/statistics.hpp"
#include "model/case_files.hpp"
#include "model/case_loader.hpp"
#include "runner/case_runner.hpp"
#include "runner/device_pool.hpp"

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

// The number of items a metric processes: primitives of a BLAS (of every BLAS, for the batched
// builds), instances, or rays of a batch (traced by the device, or by the CPU reference).
double items_of(const result::CaseResult& r, const std::string& metric) {
    auto colon = metric.find(':');
    std::string kind = metric.substr(0, colon),
                what = colon == std::string::npos ? "" : metric.substr(colon + 1);
    double all_blases = 0;
    for (const auto& b : r.builds) {
        if (b.operation == "build" && b.structure != "tlas") all_blases += static_cast<double>(b.primitive_count);
        const bool blas = b.structure == what && (b.operation == "build" || b.operation == "reused");
        if (blas && (kind == "blas_build" || kind == "compact" || kind == "serialize" || kind == "deserialize"))
            return static_cast<double>(b.primitive_count);
        if (kind == "tlas_build" && b.structure == "tlas" && b.operation == "build")
            return static_cast<double>(b.primitive_count);
    }
    if (kind == "blas_build_batched" || kind == "blas_build_one_call_each") return all_blases;
    for (const auto& b : r.batches) {
        if (kind == "trace" && b.batch == what) return static_cast<double>(b.rays);
        if (kind == "reference" && b.batch == what) return static_cast<double>(b.rays_checked);
    }
    return 0;
}

// The Google Benchmark loop over one metric: the steady state's warm-up (measure::warm_up), then
// one sample per iteration, taken from submissions of the warm-up's size, so that the figures are
// those of the same method as asbench run's. With plain_loop_repetitions, each iteration is one
// plain loop of that many repetitions (two timestamps around all of them) instead.
measure::TimingStats benchmark_loop(benchmark::State& state, const measure::Submit& submit,
                                    const measure::PlainLoop& plain_loop, uint32_t plain_loop_repetitions,
                                    const measure::RepeatOptions& repeat) {
    std::vector<double> samples;
    if (plain_loop_repetitions > 0) {
        if (!plain_loop) {
            state.SkipWithError("this metric is not the device's: it has no plain loop");
            return {};
        }
        // Warm-up: one loop, and loops until min_warmup_seconds of device time, as the steady state's.
        double warmed = 0;
        do {
            warmed += plain_loop(plain_loop_repetitions) * plain_loop_repetitions;
        } while (warmed < repeat.min_warmup_seconds && warmed > 0);
        for (auto _ : state) {
            const double t = plain_loop(plain_loop_repetitions);
            state.SetIterationTime(t);
            samples.push_back(t);
        }
        return measure::summarize(std::move(samples));
    }
    const measure::TimingMethod method = measure::warm_up(submit, repeat);
    std::vector<double> queue;
    size_t next = 0;
    for (auto _ : state) {
        if (next == queue.size()) {
            queue = submit(method.repetitions_per_submission).device_seconds;
            next = 0;
        }
        state.SetIterationTime(queue[next]);
        samples.push_back(queue[next++]);
    }
    measure::TimingStats stats = measure::summarize(std::move(samples));
    stats.method = method;
    return stats;
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    std::vector<std::string> inputs;
    std::string tier = "perf", device;
    uint32_t plain_loop_repetitions = 0;
    double warmup_seconds = -1;  // negative: the device class's default
    uint64_t iterations = 0;     // 0: Google Benchmark chooses (it reruns the case to find a count)
    for (int i = 1; i < argc; ++i) {
        auto value = [&](const char* flag) -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "asbench_benchmark: %s needs a value\n", flag);
                std::exit(2);
            }
            return argv[++i];
        };
        // A count from 1 to `most`, or exit 2 naming the flag.
        auto count = [&](const char* flag, unsigned long long most) {
            const char* text = value(flag);
            char* end = nullptr;
            const unsigned long long n = std::strtoull(text, &end, 10);
            if (end == text || *end != '\0' || n == 0 || n > most) {
                std::fprintf(stderr, "asbench_benchmark: %s %s: expected a count from 1 to %llu\n", flag, text, most);
                std::exit(2);
            }
            return n;
        };
        if (!std::strcmp(argv[i], "--cases"))
            inputs.emplace_back(value("--cases"));
        else if (!std::strcmp(argv[i], "--tier"))
            tier = value("--tier");
        else if (!std::strcmp(argv[i], "--device"))
            device = value("--device");
        else if (!std::strcmp(argv[i], "--plain-loop"))
            plain_loop_repetitions = static_cast<uint32_t>(count("--plain-loop", 100000));
        else if (!std::strcmp(argv[i], "--warmup-seconds")) {
            const char* text = value("--warmup-seconds");
            char* end = nullptr;
            const double seconds = std::strtod(text, &end);
            if (end == text || *end != '\0' || !(seconds >= 0 && seconds <= 600)) {
                std::fprintf(stderr, "asbench_benchmark: --warmup-seconds %s: expected seconds from 0 to 600\n", text);
                return 2;
            }
            warmup_seconds = seconds;
        } else if (!std::strcmp(argv[i], "--iterations"))
            iterations = count("--iterations", 1000000);
        else {
            std::fprintf(stderr, "asbench_benchmark: unknown argument %s (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (inputs.empty()) inputs.push_back(cli::default_cases_dir().string());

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
        pool = std::make_unique<runner::DevicePool>(false, device, cli::cache_dir(""), cli::spirv_dir(""));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench_benchmark: %s\n", e.what());
        return 3;
    }

    size_t registered = 0;
    for (const auto& [path, c] : cases) {
        for (const auto& metric : runner::timed_metric_names(c)) {
            ++registered;
            const fs::path case_path = path;
            const model::Case* case_model = &c;
            benchmark::internal::Benchmark* benchmark = benchmark::RegisterBenchmark(
                (c.name + "/" + metric).c_str(),
                [&pool, case_path, case_model, metric, plain_loop_repetitions, warmup_seconds](benchmark::State& state) {
                    runner::RunOptions options;
                    options.cache_dir = cli::cache_dir("");
                    options.min_warmup_seconds = warmup_seconds;
                    const measure::RepeatOptions repeat =
                        runner::repeat_options(options, pool->physical().caps.is_cpu);
                    bool measured = false;
                    options.measure = [&](const std::string& name, const measure::Submit& submit,
                                          const measure::PlainLoop& plain_loop) {
                        if (name != metric) {
                            const auto once = submit(1);
                            return measure::single_measurement(once.device_seconds.at(0), once.cpu_wall_seconds);
                        }
                        measured = true;
                        return benchmark_loop(state, submit, plain_loop, plain_loop_repetitions, repeat);
                    };
                    auto outcome = runner::run_case(*case_model, case_path, *pool, options);
                    // A warned case (a SHOULD rule, such as watertightness) measured what it timed.
                    if (outcome.verdict != result::Verdict::passed && outcome.verdict != result::Verdict::warned) {
                        state.SkipWithError(
                            (std::string(result::to_string(outcome.verdict)) + ": " + outcome.reason).c_str());
                        return;
                    }
                    // A metric the case names but did not time here (an API the device lacks, such
                    // as ray query): Google Benchmark must hear so, or it aborts on a fixed count.
                    if (!measured) {
                        state.SkipWithError(("not timed on this device: " + metric).c_str());
                        return;
                    }
                    state.SetItemsProcessed(static_cast<int64_t>(items_of(outcome, metric) *
                                                                 static_cast<double>(state.iterations())));
                })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond);
            // A fixed count runs each case once per benchmark; without it, Google Benchmark runs the
            // whole case again for each count it tries.
            if (iterations > 0) benchmark->Iterations(static_cast<benchmark::IterationCount>(iterations));
        }
    }
    if (registered == 0) {
        std::fprintf(stderr,
                     "asbench_benchmark: nothing to benchmark: %zu case(s) of tier %s found, and none times a "
                     "metric (check.timed)\n",
                     cases.size(), tier.c_str());
        return 2;
    }
    const size_t ran = benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (ran == 0) {
        std::fprintf(stderr, "asbench_benchmark: --benchmark_filter matched none of the %zu benchmark(s)\n",
                     registered);
        return 2;
    }
    return 0;
}
