// asbench: the command line. Subcommands devices, validate, run, measure, report, baseline, merge, curve, fuzz;
// each is a function of its own file (cmd_*.cpp), this file only wires them to CLI11.
// Exit codes: 0 all passed; 1 a case failed or regressed, or the run is incomplete; 2 usage or
// input error; 3 device or environment error.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "cli/cmd_fuzz.hpp"
#include "cli/cmd_run.hpp"
#include "cli/validators.hpp"
#include "io/bounded_read.hpp"
#include "measure/repeat.hpp"
#include "cli/version.hpp"
#include "vulkan/vk.hpp"

using namespace asb;
using namespace asb::cli;

namespace {

std::string warmup_help() {
    char text[200];
    std::snprintf(text, sizeof text,
                  "least warm-up of each timing, in seconds of back-to-back submissions (default: 0 on a CPU "
                  "implementation, %g on a GPU)", measure::kGpuMinWarmupSeconds);
    return text;
}

// The options run and measure share: the device, the run folder, the caches and the timing.
void add_device_and_timing_options(CLI::App& app, RunArgs& ra) {
    app.add_option("--device", ra.device, "device index or name substring (default: lavapipe when present)");
    app.add_flag("--validate", ra.validate, "run under VK_LAYER_KHRONOS_validation; every message fails its case");
    app.add_flag("--force-baseline", ra.force_baseline, "compare with a baseline of another device or driver");
    app.add_option("--reports", ra.reports_dir, "reports folder (default: reports)");
    app.add_option("--cache-dir", ra.cache_dir, "reference-result and pipeline cache (default: .cache/asbench)");
    app.add_option("--spirv-dir", ra.spirv_dir, "compiled probes");
    app.add_option("--target-error", ra.target_error, "relative error of the median to reach per timing")
        ->check(finite_range(1e-5, 1.0))
        ->capture_default_str();
    app.add_option("--time-budget", ra.time_budget, "seconds per timed metric")
        ->check(finite_range(0.0, 3600.0))
        ->capture_default_str();
    app.add_option("--warmup-seconds", ra.warmup_seconds, warmup_help())->check(finite_range(0.0, 600.0));
    app.add_flag("-q,--quiet", ra.quiet, "only what did not pass, or warned");
    app.add_flag("--no-isolation", ra.no_isolation,
                 "run every case in this process (for debugging: gdb; a crash or hang stops the run)");
}

void add_run_options(CLI::App& run, RunArgs& ra) {
    run.add_option("cases", ra.cases, "case files or folders (default: the cases folder); a file named runs whatever its tier");
    run.add_option("--tier", ra.tier, "quick, full, stress, perf or all")
        ->check(CLI::IsMember({"quick", "full", "stress", "perf", "all"}))
        ->capture_default_str();
    run.add_option("--filter", ra.filters, "run only cases whose name matches this glob (repeatable)");
    add_device_and_timing_options(run, ra);
    run.add_option("--baseline", ra.baseline, "baseline file (default: baselines/<device>-<driver>.json if present)");
    run.add_flag("--no-baseline", ra.no_baseline, "do not compare with a baseline");
    run.add_option("--baselines", ra.baselines_dir, "baselines folder");
    run.add_flag("--strict", ra.strict, "SHOULD rules (watertightness) fail instead of warn");
    run.add_flag("--require-all", ra.require_all,
                 "an optional input that is absent (a mesh another package installs) fails its case instead of skipping it");
    run.add_flag("-v,--verbose", ra.verbose, "every change against the baseline");
    run.add_option("--shard", ra.shard, "run shard K of N (K/N, 0-based) of the selected cases");
    run.add_option("--memory-limit-mib", ra.memory_limit_mib,
                   "skip a case whose estimated device and host memory together exceed this (default: the device's "
                   "heap and the host's available memory)")
        ->check(finite_range(1.0, 1e9));
    run.add_option("--case-timeout", ra.case_timeout,
                   "seconds a case's worker may run before it is killed (default: scaled to the case)")
        ->check(finite_range(0.1, 1e6));
}

void add_measure_options(CLI::App& measure, MeasureArgs& ma) {
    RunArgs& ra = ma.run;
    measure.add_option("meshes", ma.meshes, "mesh files (OBJ, glTF, and what assimp reads: PLY, STL, FBX, DAE, ...)")
        ->required();
    measure.add_option("--build-flags", ma.preferences,
                       "build preferences, each build flag names joined by '+' (repeatable; default: prefer_fast_trace, "
                       "prefer_fast_trace+allow_compaction, prefer_fast_build, prefer_fast_build+allow_compaction, "
                       "low_memory); allow_compaction also compacts");
    measure.add_option("--trace", ma.trace, "WIDTHxHEIGHT: also time a camera batch framed on the mesh's bounds");
    measure.add_option("--emit-case", ma.emit_case,
                       "write the equivalent case file: this file for one case, else a folder of them");
    measure.add_option("--parts", ma.parts, "a mesh of several parts as one BLAS of one geometry per part, or one BLAS per part")
        ->check(CLI::IsMember({"one-blas", "blas-per-part"}))
        ->capture_default_str();
    measure.add_option("--baseline", ra.baseline, "compare with this baseline (default: none)");
    add_device_and_timing_options(measure, ra);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"asbench: tests and benchmarks of Vulkan ray-tracing acceleration structures"};
    app.require_subcommand(1);
    app.set_version_flag("--version", version_text(),
                         "print the version, git commit, build type and Vulkan headers version");

    auto* devices = app.add_subcommand("devices", "List Vulkan devices with their ray-tracing features and properties");

    std::vector<std::string> validate_files;
    auto* validate = app.add_subcommand("validate", "Check case files without touching a device");
    validate->add_option("cases", validate_files, "case files or folders (default: the cases folder)");

    RunArgs ra;
    auto* run = app.add_subcommand("run", "Run cases on a device and write a report");
    add_run_options(*run, ra);

    MeasureArgs ma;
    auto* measure = app.add_subcommand(
        "measure", "Build mesh files under each build preference: sizes, bytes per triangle, compaction, timings");
    add_measure_options(*measure, ma);

    std::vector<std::string> report_inputs;
    std::string report_out = "report.html";
    auto* rep = app.add_subcommand("report", "Regenerate the HTML page from one or more results.json files");
    rep->add_option("results", report_inputs, "results.json files or run folders")->required();
    rep->add_option("-o,--output", report_out, "output page")->capture_default_str();

    std::vector<std::string> merge_inputs;
    std::string merge_reports = "reports";
    auto* merge = app.add_subcommand("merge", "Combine shard results into one report");
    merge->add_option("results", merge_inputs, "results.json files or run folders of the shards")->required();
    merge->add_option("--reports", merge_reports, "reports folder")->capture_default_str();

    CompareArgs ca;
    auto* compare = app.add_subcommand(
        "compare", "A against B now: the same cases on two devices, drivers or environments, timed in interleaved rounds");
    compare->add_option("cases", ca.cases, "case files or folders (default: the cases folder)");
    compare->add_option("--tier", ca.tier, "quick, full, stress, perf or all")
        ->check(CLI::IsMember({"quick", "full", "stress", "perf", "all"}))
        ->capture_default_str();
    compare->add_option("--filter", ca.filters, "only cases whose name matches this glob (repeatable)");
    compare->add_option("--shard", ca.shard, "shard K of N of the selected cases");
    compare->add_option("--a-device", ca.a_device, "side A's device (index or name substring)");
    compare->add_option("--b-device", ca.b_device, "side B's device (index or name substring)");
    compare->add_option("--a-env", ca.a_env, "NAME=VALUE in side A's environment, e.g. VK_DRIVER_FILES=... (repeatable)");
    compare->add_option("--b-env", ca.b_env, "NAME=VALUE in side B's environment, e.g. LP_NUM_THREADS=1 (repeatable)");
    compare->add_option("--a-cgroup", ca.a_cgroup, "a cgroup folder side A's worker joins (cgroup v1 cpu: to slow it)");
    compare->add_option("--b-cgroup", ca.b_cgroup, "a cgroup folder side B's worker joins");
    compare->add_option("--a-name", ca.a_name, "side A's label in reports");
    compare->add_option("--b-name", ca.b_name, "side B's label in reports");
    compare->add_option("--confidence", ca.confidence, "of the ratio's interval")
        ->check(finite_range(0.5, 0.9999))
        ->capture_default_str();
    compare->add_option("--threshold", ca.threshold, "relative difference that makes B slower or faster")
        ->check(finite_range(0.0, 10.0))
        ->capture_default_str();
    compare->add_option("--target-error", ca.target_error, "half width of the ratio's interval (in logs) to stop at")
        ->check(finite_range(1e-4, 1.0))
        ->capture_default_str();
    compare->add_option("--max-rounds", ca.max_rounds, "rounds per metric at most (one block)")
        ->check(CLI::Range(8u, 100000u))
        ->capture_default_str();
    compare->add_option("--blocks", ca.blocks,
                        "blocks of rounds, each on a fresh pair of processes (two processes of one driver differ: "
                        "the interval is over blocks); 1: one pair, rounds until the target")
        ->check(CLI::Range(1u, 1000u))
        ->capture_default_str();
    compare->add_option("--rounds-per-block", ca.rounds_per_block, "rounds of each metric in each block")
        ->check(CLI::Range(1u, 100000u))
        ->capture_default_str();
    compare->add_option("--time-budget", ca.time_budget, "seconds of rounds per metric and side")
        ->check(finite_range(0.0, 3600.0))
        ->capture_default_str();
    compare->add_option("--warmup-seconds", ca.warmup_seconds, warmup_help())->check(finite_range(0.0, 600.0));
    compare->add_option("--rewarm", ca.rewarm,
                        "untimed submissions before each round (default: 1 on a GPU, whose clocks fall while the other side works; 0 on a CPU)")
        ->check(CLI::Range(0, 100));
    compare->add_flag("--strict", ca.strict, "SHOULD rules fail instead of warn");
    compare->add_option("--reports", ca.reports_dir, "reports folder (default: reports)");
    compare->add_option("--cache-dir", ca.cache_dir, "reference-result and pipeline cache");
    compare->add_option("--spirv-dir", ca.spirv_dir, "compiled probes");

    FuzzArgs fa;
    auto* fuzz = add_fuzz_command(app, fa);

    BaselineUpdateArgs ba;
    auto* base = app.add_subcommand("baseline", "Manage baselines");
    base->require_subcommand(1);
    auto* update = base->add_subcommand(
        "update", "Write the baseline of one or more runs (oldest first), atomically; each timing keeps every run's figure");
    update->add_option("results", ba.runs, "results.json files or run folders (default: reports/latest)");
    update->add_option("--baselines", ba.baselines_dir, "baselines folder (default: baselines)");
    update->add_option("--output", ba.output, "baseline file (default: <baselines>/<device>-<driver>.json)");
    update->add_flag("--allow-failures", ba.allow_failures, "accept a run with unexpected failures");
    update->add_flag("--append", ba.append, "add the runs to the existing baseline's runs instead of replacing them");
    update->add_option("--expect-failure", ba.expect_failures,
                       "CASE=REASON: record CASE as an expected failure with its reason (repeatable)");

    std::string cache_action, cache_option;
    auto* cache = app.add_subcommand("cache", "Check or clear the caches of reference results and pipelines");
    cache->add_option("action", cache_action, "verify (every entry checked) or clear (every entry removed)")
        ->required()
        ->check(CLI::IsMember({"verify", "clear"}));
    cache->add_option("--cache-dir", cache_option, "the cache (default: .cache/asbench, or ASBENCH_CACHE_DIR)");

    std::string curve_input, curve_case;
    auto* curve = app.add_subcommand(
        "curve",
        "Print a case's error-against-effort curves: the relative error of each timing's median "
        "after every submission, with the time spent, to pick the cheapest --target-error/--time-budget");
    curve->add_option("results", curve_input, "results.json or run folder")->required();
    curve->add_option("--case", curve_case, "the case")->required();

    double max_input_mib = static_cast<double>(io::max_input_bytes()) / (1 << 20);
    app.add_option("--max-input-mib", max_input_mib, "the largest case, included or mesh file read, in MiB")
        ->check(finite_range(1e-3, 1 << 20))
        ->capture_default_str();

    try {
        app.parse(argc, argv);
        io::set_max_input_bytes(static_cast<size_t>(max_input_mib * (1 << 20)));
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? exit_ok : exit_input;
    }

    try {
        if (*devices) return cmd_devices();
        if (*validate) return cmd_validate(validate_files);
        if (*run) return cmd_run(ra);
        if (*measure) return cmd_measure(ma);
        if (*compare) return cmd_compare(ca);
        if (*fuzz) return cmd_fuzz(fa);
        if (*rep) return cmd_report(report_inputs, report_out);
        if (*merge) return cmd_merge(merge_inputs, merge_reports);
        if (*update) return cmd_baseline_update(ba);
        if (*curve) return cmd_curve(curve_input, curve_case);
        if (*cache) return cmd_cache(cache_action, cache_option);
    } catch (const vk::VulkanError& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_input;
    }
    return exit_input;
}
