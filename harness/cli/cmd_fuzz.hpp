// asbench fuzz: random valid cases through the normal pipeline (isolated worker, device,
// reference), each failure shrunk to a minimal case file (harness/fuzz).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz/generate.hpp"

namespace asb::cli {

struct FuzzArgs {
    std::string device;
    double seconds = 60;
    std::optional<uint64_t> seed;  // default: from the clock, printed and written everywhere
    uint64_t cases = 0;            // 0: until --seconds are spent
    std::string out;               // default: reports/fuzz-<utc>-<seed>
    bool validate = false;
    std::string baseline, baselines_dir, cases_dir, cache_dir, spirv_dir;
    bool no_baseline = false;
    size_t batch = 16;
    size_t max_shrink_candidates = 2000;
    double case_timeout = 0;
    fuzz::GenerateOptions generate;
};

// Adds the subcommand and its options to `app`.
CLI::App* add_fuzz_command(CLI::App& app, FuzzArgs& args);
int cmd_fuzz(const FuzzArgs& args);

}  // namespace asb::cli
