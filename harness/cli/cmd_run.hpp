// The subcommands, each in its own file; main.cpp parses the command line into these.
#pragma once

#include <string>
#include <vector>

#include "cli/cli.hpp"

namespace asb::cli {

struct RunArgs {
    std::vector<std::string> cases;
    std::string tier = "quick";
    std::vector<std::string> filters;
    std::string device;
    bool validate = false;
    std::string baseline;
    bool no_baseline = false;
    bool force_baseline = false;
    std::string reports_dir;
    std::string baselines_dir;
    std::string cache_dir;
    std::string spirv_dir;
    double target_error = 0.02;
    double time_budget = 2.0;
    double warmup_seconds = -1;  // negative: the device class's default
    bool strict = false;
    bool quiet = false, verbose = false;
    std::string shard;
    bool no_isolation = false;
    bool require_all = false;
    double case_timeout = 0;  // seconds; 0: scaled to each case
    double memory_limit_mib = 0;  // 0: none beyond the device's heap and the host's memory
};
int cmd_run(const RunArgs& args);

// The part of cmd_run after the selection: runs `selection` (which outlives the call) into a new
// run folder under the options of `args` (its cases, tier, filters and shard are not read),
// recording `command_line` in results.json; the finished run is copied to `finished` where given.
// Returns cmd_run's exit code.
int run_selected(const RunArgs& args, const Selected& selection, const std::string& command_line,
                 result::RunResult* finished);

// asbench measure: build (and optionally trace) mesh files under each build preference, through
// ordinary cases run by run_selected, and print their sizes and timings (cmd_measure.cpp).
struct MeasureArgs {
    RunArgs run;  // device, reports, baseline, timing and isolation options
    std::vector<std::string> meshes;
    std::vector<std::string> preferences;  // each build flag names joined by '+'; empty: the default five
    std::string trace;                     // "WIDTHxHEIGHT": a camera batch framed on the mesh; empty: none
    std::string emit_case;                 // file (one case) or folder (several) to write the cases to
    std::string parts = "one-blas";        // or "blas-per-part"
};
int cmd_measure(const MeasureArgs& args);

struct CompareArgs {
    std::vector<std::string> cases;
    std::string tier = "quick";
    std::vector<std::string> filters;
    std::string shard;
    std::string a_device, b_device, a_name, b_name;
    std::vector<std::string> a_env, b_env;  // NAME=VALUE
    std::string a_cgroup, b_cgroup;
    double confidence = 0.99;
    double threshold = 0.01;
    double target_error = 0.01;  // half width of the ratio's interval, in logs
    uint32_t max_rounds = 200;
    uint32_t blocks = 6;             // fresh pairs of processes
    uint32_t rounds_per_block = 8;   // rounds of each metric in each block (with several blocks)
    double time_budget = 4.0;    // seconds of rounds per metric and side (one block)
    double warmup_seconds = -1;  // negative: the device class's default
    int rewarm = -1;
    bool strict = false;
    std::string reports_dir, cache_dir, spirv_dir;
};
int cmd_compare(const CompareArgs& args);

struct BaselineUpdateArgs {
    std::vector<std::string> runs;  // results.json files or run folders, oldest first
    std::string baselines_dir, output;
    bool allow_failures = false;
    bool append = false;
    std::vector<std::string> expect_failures;  // CASE=REASON
};
int cmd_baseline_update(const BaselineUpdateArgs& args);

// verify: every entry of the caches checked (exit 1 when one is bad); clear: every entry removed.
int cmd_cache(const std::string& action, const std::string& cache_option);

int cmd_devices();
int cmd_validate(const std::vector<std::string>& files);
int cmd_report(const std::vector<std::string>& inputs, const std::string& output);
int cmd_merge(const std::vector<std::string>& inputs, const std::string& reports_dir);
int cmd_curve(const std::string& input, const std::string& case_name);

// The runs named (results.json files or run folders, a killed run's journal included).
std::vector<result::RunResult> read_runs(const std::vector<std::string>& inputs);

}  // namespace asb::cli
