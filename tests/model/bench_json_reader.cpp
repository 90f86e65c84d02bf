// The JSON reader on a big explicit positions array (issue 22): the document parse with and
// without packed numeric arrays, and the whole case load (parse, packed read, model).
//
//   bench_json_reader [--mib N] [--write PATH] [Google Benchmark options]
//
// --mib: size of the generated case text (default 32); --write PATH: also write it to PATH (for
// peak memory of `asbench validate PATH` under /usr/bin/time -v) and exit.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "io/json_document.hpp"
#include "model/case_loader.hpp"

namespace {

std::size_t g_mib = 32;
std::string g_text;

// A case of one triangle geometry with index_type none: about `bytes` of text, one vertex a line.
std::string positions_case(std::size_t bytes) {
    std::string text = "{\n  \"name\": \"bench.positions\",\n  \"geometries\": [{\"name\": \"g\", \"positions\": [\n";
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
    char line[96];
    std::size_t vertices = 0;
    while (text.size() < bytes || vertices % 3 != 0) {
        const int n = std::snprintf(line, sizeof line, "%s    [%.9g, %.9g, %.9g]", vertices ? ",\n" : "",
                                    static_cast<double>(u(rng)), static_cast<double>(u(rng)),
                                    static_cast<double>(u(rng)));
        text.append(line, static_cast<std::size_t>(n));
        ++vertices;
    }
    text += "\n  ]}]\n}\n";
    return text;
}

void parse(benchmark::State& state, std::size_t pack_from) {
    for (auto _ : state) {
        auto result = asb::io::json::read_document(g_text, {.pack_numeric_arrays_from = pack_from});
        if (!result.document) state.SkipWithError("the generated text does not parse");
        benchmark::DoNotOptimize(result);
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_text.size()));
}

void BM_parse_dom(benchmark::State& state) {
    parse(state, 0);
}
void BM_parse_packed(benchmark::State& state) {
    parse(state, 1024);
}

void BM_load_case(benchmark::State& state) {
    for (auto _ : state) {
        auto result = asb::model::load_case_text(g_text, "bench.json", ".");
        if (!result.value) state.SkipWithError("the generated case does not load");
        benchmark::DoNotOptimize(result);
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_text.size()));
}

BENCHMARK(BM_parse_dom)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_parse_packed)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_load_case)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    const char* write_path = nullptr;
    int kept = 1;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--mib") == 0 && i + 1 < argc) {
            g_mib = static_cast<std::size_t>(std::strtoull(argv[++i], nullptr, 10));
        } else if (std::strcmp(argv[i], "--write") == 0 && i + 1 < argc) {
            write_path = argv[++i];
        } else {
            argv[kept++] = argv[i];
        }
    }
    argc = kept;
    g_text = positions_case(g_mib << 20);
    if (write_path != nullptr) {
        std::ofstream(write_path, std::ios::binary) << g_text;
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
