// asbench: the command line. Subcommands devices, validate, run, report, baseline, merge.
// Exit codes: 0 all passed; 1 a case failed or regressed; 2 usage or input error;
// 3 device or environment error.
#include <unistd.h>

#include <fnmatch.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>

#include "baseline/baseline.hpp"
#include "io/atomic_file.hpp"
#include "model/case_loader.hpp"
#include "report/progress.hpp"
#include "report/report.hpp"
#include "runner/case_runner.hpp"
#include "runner/device_pool.hpp"
#include "runner/isolation.hpp"

namespace fs = std::filesystem;
using namespace asb;

namespace {

constexpr int exit_ok = 0, exit_failed = 1, exit_input = 2, exit_device = 3;

#ifndef ASBENCH_DEFAULT_SPIRV_DIR
#define ASBENCH_DEFAULT_SPIRV_DIR ""
#endif
#ifndef ASBENCH_DEFAULT_SOURCE_DIR
#define ASBENCH_DEFAULT_SOURCE_DIR ""
#endif
#ifndef ASBENCH_VERSION
#define ASBENCH_VERSION "0"
#endif

// The signal (SIGINT, SIGTERM) that asked the run to stop; 0 while none has.
volatile std::sig_atomic_t interrupted = 0;
void on_interrupt(int signal_number) {
    interrupted = signal_number;
}

// Without SA_RESTART, so that a wait for a worker wakes up at once.
void install_interrupt_handlers() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

fs::path executable_dir() {
    std::error_code ec;
    auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : p.parent_path();
}

// The first existing of: the option, $ENV, next to the executable, the build tree's default.
fs::path locate(const std::string& option, const char* env, const fs::path& beside_exe,
                const fs::path& built_in) {
    if (!option.empty()) return option;
    if (const char* e = std::getenv(env); e && *e) return e;
    if (!beside_exe.empty() && fs::exists(beside_exe)) return beside_exe;
    return built_in;
}

fs::path default_cases_dir() {
    return locate("", "ASBENCH_CASES_DIR", executable_dir() / "cases",
                  fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "cases");
}

// Case files named or found under named folders; `scenes/` folders hold included pieces.
std::vector<fs::path> collect_cases(const std::vector<std::string>& args, std::vector<std::string>& errors) {
    std::vector<fs::path> out;
    std::vector<std::string> inputs = args;
    if (inputs.empty()) inputs.push_back(default_cases_dir().string());
    for (const auto& a : inputs) {
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            std::vector<fs::path> found;
            for (auto it = fs::recursive_directory_iterator(a, ec); it != fs::recursive_directory_iterator();
                 ++it) {
                if (it->is_directory() && it->path().filename() == "scenes") {
                    it.disable_recursion_pending();
                    continue;
                }
                if (it->is_regular_file() && it->path().extension() == ".json" &&
                    it->path().filename() != "schema.json")
                    found.push_back(it->path());
            }
            std::sort(found.begin(), found.end());
            out.insert(out.end(), found.begin(), found.end());
        } else if (fs::exists(a, ec)) {
            out.emplace_back(a);
        } else {
            errors.push_back(a + ": no such file or folder");
        }
    }
    return out;
}

std::string utc_now(const char* format) {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, format, &tm);
    return buf;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw std::runtime_error(p.string() + ": cannot read");
    return {std::istreambuf_iterator<char>(in), {}};
}

const char* yes(bool b) {
    return b ? "yes" : "no";
}

int cmd_devices() {
    vk::Instance instance(false);
    const auto& devices = instance.physical_devices();
    if (devices.empty()) {
        std::fprintf(stderr, "asbench: no Vulkan 1.2 device is visible\n");
        return exit_device;
    }
    for (size_t i = 0; i < devices.size(); ++i) {
        const auto& c = devices[i].caps;
        std::printf("[%zu] %s\n", i, c.device_name.c_str());
        std::printf("    driver: %s %s (%s), Vulkan %s, vendor 0x%04x device 0x%04x\n", c.driver_name.c_str(),
                    c.driver_version.c_str(), c.driver_info.c_str(), c.api_version.c_str(), c.vendor_id,
                    c.device_id);
        std::printf("    baseline key: %s\n", runner::baseline_key(c).c_str());
        std::printf("    acceleration structure: %s, ray tracing pipeline: %s, ray query: %s\n",
                    yes(c.acceleration_structure), yes(c.ray_tracing_pipeline), yes(c.ray_query));
        std::printf(
            "    position fetch: %s, ray tracing maintenance1: %s, primitive culling: %s, host commands: "
            "%s\n",
            yes(c.position_fetch), yes(c.maintenance1), yes(c.primitive_culling), yes(c.host_commands));
        std::printf(
            "    shader group handle size %u, handle alignment %u, base alignment %u, max recursion depth "
            "%u\n",
            c.shader_group_handle_size, c.shader_group_handle_alignment, c.shader_group_base_alignment,
            c.max_ray_recursion_depth);
        std::printf(
            "    scratch offset alignment %u, max primitives %llu, max instances %llu, max geometries %llu\n",
            c.min_scratch_offset_alignment, static_cast<unsigned long long>(c.max_primitive_count),
            static_cast<unsigned long long>(c.max_instance_count),
            static_cast<unsigned long long>(c.max_geometry_count));
        std::printf("    timestamp period %g ns, valid bits %u\n", static_cast<double>(c.timestamp_period),
                    c.timestamp_valid_bits);
    }
    return exit_ok;
}

int cmd_validate(const std::vector<std::string>& args) {
    std::vector<std::string> errors;
    auto files = collect_cases(args, errors);
    for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    size_t bad = 0;
    for (const auto& f : files) {
        auto result = model::load_case_file(f);
        if (result.errors.empty()) {
            std::printf("%s: ok (%s)\n", f.string().c_str(), result.value->name.c_str());
        } else {
            ++bad;
            for (const auto& d : result.errors)
                std::fprintf(stderr, "%s\n", model::format_diagnostic(d).c_str());
        }
    }
    return (bad > 0 || !errors.empty()) ? exit_input : exit_ok;
}

struct RunArgs {
    std::vector<std::string> cases;
    std::string tier = "quick";
    std::vector<std::string> filters;
    std::string device;
    bool validate = false;
    std::string baseline;
    bool no_baseline = false;
    std::string reports_dir;
    std::string baselines_dir;
    std::string cache_dir;
    std::string spirv_dir;
    double target_error = 0.02;
    double time_budget = 2.0;
    bool strict = false;
    bool quiet = false, verbose = false;
    std::string shard;
    bool no_isolation = false;
    double case_timeout = 0;  // seconds; 0: scaled to each case
    bool test_corrupt_instance = false;
};

int cmd_run(const RunArgs& a) {
    std::vector<std::string> errors;
    auto files = collect_cases(a.cases, errors);
    uint32_t shard_k = 0, shard_n = 1;
    if (!a.shard.empty()) {
        if (std::sscanf(a.shard.c_str(), "%u/%u", &shard_k, &shard_n) != 2 || shard_n == 0 ||
            shard_k >= shard_n)
            errors.push_back("--shard " + a.shard + ": expected K/N with 0 <= K < N");
    }
    // Load every case first: bad input stops the run before any device work.
    std::vector<std::pair<fs::path, model::Case>> cases;
    for (const auto& f : files) {
        auto result = model::load_case_file(f);
        if (!result.errors.empty()) {
            for (const auto& d : result.errors) errors.push_back(model::format_diagnostic(d));
            continue;
        }
        cases.emplace_back(f, std::move(*result.value));
    }
    if (!errors.empty()) {
        for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
        std::fprintf(stderr, "asbench: %zu error(s); nothing was run\n", errors.size());
        return exit_input;
    }
    std::vector<std::pair<fs::path, model::Case>> selected;
    for (auto& [path, c] : cases) {
        if (a.tier != "all" && std::string(model::to_string(c.tier)) != a.tier) continue;
        if (!a.filters.empty()) {
            bool match = false;
            for (const auto& g : a.filters) match = match || fnmatch(g.c_str(), c.name.c_str(), 0) == 0;
            if (!match) continue;
        }
        selected.emplace_back(path, std::move(c));
    }
    std::sort(selected.begin(), selected.end(),
              [](auto& x, auto& y) { return x.second.name < y.second.name; });
    for (size_t i = 1; i < selected.size(); ++i)
        if (selected[i].second.name == selected[i - 1].second.name) {
            std::fprintf(stderr, "%s: case name \"%s\" is also used by %s\n",
                         selected[i].first.string().c_str(), selected[i].second.name.c_str(),
                         selected[i - 1].first.string().c_str());
            return exit_input;
        }
    if (shard_n > 1) {  // deterministic: by position in the name-sorted list
        std::vector<std::pair<fs::path, model::Case>> mine;
        for (size_t i = 0; i < selected.size(); ++i)
            if (i % shard_n == shard_k) mine.push_back(std::move(selected[i]));
        selected = std::move(mine);
    }

    const fs::path source(ASBENCH_DEFAULT_SOURCE_DIR);
    fs::path spirv =
        locate(a.spirv_dir, "ASBENCH_SPIRV_DIR", executable_dir() / "spirv", ASBENCH_DEFAULT_SPIRV_DIR);
    fs::path cache = a.cache_dir.empty()
                         ? (std::getenv("ASBENCH_CACHE_DIR") ? fs::path(std::getenv("ASBENCH_CACHE_DIR"))
                                                             : fs::path(".cache/asbench"))
                         : fs::path(a.cache_dir);
    fs::path reports = a.reports_dir.empty() ? fs::path("reports") : fs::path(a.reports_dir);
    fs::path baselines =
        a.baselines_dir.empty()
            ? locate("", "ASBENCH_BASELINES_DIR", executable_dir() / "baselines", source / "baselines")
            : fs::path(a.baselines_dir);

    runner::RunOptions options;
    options.target_relative_error = a.target_error;
    options.time_budget_seconds = a.time_budget;
    options.strict = a.strict;
    options.cache_dir = cache;
    options.corrupt_device_instance_transform = a.test_corrupt_instance;

    runner::WorkerOptions worker;
    worker.validation = a.validate;
    worker.device_selector = a.device;
    worker.cache_dir = cache;
    worker.spirv_dir = spirv;
    worker.run = options;
    worker.timeouts.time_budget_seconds = a.time_budget;
    if (a.validate) worker.timeouts.slowdown = 3;
    if (a.case_timeout > 0) worker.timeouts.fixed_seconds = a.case_timeout;
    worker.hooks = runner::TestHooks::from_environment();

    install_interrupt_handlers();  // before any worker exists, so none is orphaned by a ^C

    // Isolated, the parent never loads the driver: the persistent worker that runs the cases (a
    // new one after a case that cost it its life) names the device, and keeps it open for them.
    // In-process, one pool serves every case (and shares identical BLASes and pipelines between
    // them). The run's duration includes opening the device.
    auto start = std::chrono::steady_clock::now();
    std::unique_ptr<runner::DevicePool> pool;
    std::unique_ptr<runner::CaseWorker> case_worker;
    result::DeviceIdentity device;
    bool device_is_cpu = false;
    try {
        if (a.no_isolation) {
            pool = std::make_unique<runner::DevicePool>(a.validate, a.device, cache, spirv);
            device = runner::identity_of(pool->physical().caps);
            device_is_cpu = pool->physical().caps.is_cpu;
        } else {
            case_worker = std::make_unique<runner::CaseWorker>(selected, worker);
            auto probe = case_worker->probe();
            device = probe.identity;
            device_is_cpu = probe.is_cpu;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }

    result::RunResult run;
    run.device = device;
    run.started_utc = utc_now("%Y-%m-%dT%H:%M:%SZ");
    run.run_id = utc_now("%Y%m%d-%H%M%S") + "-" + run.device.baseline_key +
                 (shard_n > 1 ? "-shard" + std::to_string(shard_k) + "of" + std::to_string(shard_n) : "");
    run.asbench_version = ASBENCH_VERSION;
    run.command_line = "asbench run";
    for (const auto& c : a.cases) run.command_line += " " + c;
    run.command_line += " --tier " + a.tier;
    if (!a.shard.empty()) run.command_line += " --shard " + a.shard;
    if (a.validate) run.command_line += " --validate";

    auto verbosity = a.quiet     ? report::Verbosity::quiet
                     : a.verbose ? report::Verbosity::verbose
                                 : report::Verbosity::normal;
    report::ProgressReporter progress(stdout, ::isatty(STDOUT_FILENO) != 0, verbosity);
    for (size_t i = 0; i < selected.size(); ++i) {
        if (interrupted) {
            run.complete = false;
            break;
        }
        const auto& [path, c] = selected[i];
        progress.case_started(c.name, i, selected.size());
        if (pool) {
            run.cases.push_back(runner::run_case_guarded(c, path, *pool, options));
        } else {
            auto isolated = case_worker->run(i, interrupted, [&progress] { progress.refresh(); });
            run.cases.push_back(std::move(isolated.result));
            if (isolated.interrupted) run.complete = false;
        }
        progress.case_finished(run.cases.back());
        if (!run.complete) break;
    }
    if (case_worker)
        if (auto teardown_problem = case_worker->finish())
            std::fprintf(stderr, "asbench: %s\n", teardown_problem->c_str());
    if (interrupted) {
        run.complete = false;
        std::fprintf(
            stderr,
            "asbench: interrupted by %s: %zu of %zu case(s) recorded; the report is marked incomplete\n",
            runner::describe_signal(interrupted).c_str(), run.cases.size(), selected.size());
    }
    run.duration_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    // Baseline: the one named, or the committed one of this device and driver.
    std::vector<report::BaselineChangeLine> lines;
    bool regressed = false;
    bool have_baseline = false;
    if (!a.no_baseline) {
        fs::path bpath =
            a.baseline.empty() ? baseline::baseline_path(baselines, run.device) : fs::path(a.baseline);
        if (fs::exists(bpath)) {
            try {
                auto b = baseline::read_baseline(bpath);
                baseline::apply_expected_failures(b, run);
                baseline::CompareOptions copts;
                copts.timing = measure::regression_options_for(device_is_cpu);
                auto cmp = baseline::compare_with_baseline(b, run, copts);
                have_baseline = true;
                regressed = cmp.regressed;
                for (const auto& ch : cmp.changes)
                    lines.push_back({ch.case_name, std::string(baseline::to_string(ch.kind)),
                                     baseline::describe(ch), ch.regressed});
            } catch (const std::exception& e) {
                std::fprintf(stderr, "asbench: %s\n", e.what());
                return exit_input;
            }
        } else if (!a.baseline.empty()) {
            std::fprintf(stderr, "asbench: --baseline %s: no such file\n", a.baseline.c_str());
            return exit_input;
        }
    }

    fs::path folder;
    try {
        folder = report::write_report_folder(reports, run, have_baseline ? &lines : nullptr);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }
    progress.finish(run, folder);
    for (const auto& l : lines)
        if (l.regression || verbosity == report::Verbosity::verbose)
            std::printf("%s %s\n", l.regression ? "REGRESSION" : "change", l.text.c_str());

    bool failed = !run.complete || regressed;
    for (const auto& c : run.cases)
        failed = failed || c.verdict == result::Verdict::failed || c.verdict == result::Verdict::error ||
                 c.verdict == result::Verdict::crashed || c.verdict == result::Verdict::timed_out;
    return failed ? exit_failed : exit_ok;
}

std::vector<result::RunResult> read_results(const std::vector<std::string>& files) {
    std::vector<result::RunResult> runs;
    for (const auto& f : files) {
        fs::path p = f;
        if (fs::is_directory(p)) p /= "results.json";
        runs.push_back(report::results_from_json(read_text(p), p.string()));
    }
    return runs;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"asbench: tests and benchmarks of Vulkan ray-tracing acceleration structures"};
    app.require_subcommand(1);
    app.set_version_flag("--version", ASBENCH_VERSION);

    auto* devices =
        app.add_subcommand("devices", "List Vulkan devices with their ray-tracing features and properties");

    std::vector<std::string> validate_files;
    auto* validate = app.add_subcommand("validate", "Check case files without touching a device");
    validate->add_option("cases", validate_files, "case files or folders (default: the cases folder)");

    RunArgs ra;
    auto* run = app.add_subcommand("run", "Run cases on a device and write a report");
    run->add_option("cases", ra.cases, "case files or folders (default: the cases folder)");
    run->add_option("--tier", ra.tier, "quick, full, stress, perf or all")
        ->check(CLI::IsMember({"quick", "full", "stress", "perf", "all"}))
        ->capture_default_str();
    run->add_option("--filter", ra.filters, "run only cases whose name matches this glob (repeatable)");
    run->add_option("--device", ra.device, "device index or name substring (default: lavapipe when present)");
    run->add_flag("--validate", ra.validate,
                  "run under VK_LAYER_KHRONOS_validation; every message fails its case");
    run->add_option("--baseline", ra.baseline,
                    "baseline file (default: baselines/<device>-<driver>.json if present)");
    run->add_flag("--no-baseline", ra.no_baseline, "do not compare with a baseline");
    run->add_option("--reports", ra.reports_dir, "reports folder (default: reports)");
    run->add_option("--baselines", ra.baselines_dir, "baselines folder");
    run->add_option("--cache-dir", ra.cache_dir,
                    "reference-result and pipeline cache (default: .cache/asbench)");
    run->add_option("--spirv-dir", ra.spirv_dir, "compiled probes");
    run->add_option("--target-error", ra.target_error, "relative error of the median to reach per timing")
        ->check(CLI::Range(1e-5, 1.0))
        ->capture_default_str();
    run->add_option("--time-budget", ra.time_budget, "seconds per timed metric")
        ->check(CLI::Range(0.0, 3600.0))
        ->capture_default_str();
    run->add_flag("--strict", ra.strict, "SHOULD rules (watertightness) fail instead of warn");
    run->add_flag("-q,--quiet", ra.quiet, "only what did not pass");
    run->add_flag("-v,--verbose", ra.verbose, "every change against the baseline");
    run->add_option("--shard", ra.shard, "run shard K of N (K/N, 0-based) of the selected cases");
    run->add_flag("--no-isolation", ra.no_isolation,
                  "run every case in this process (for debugging: gdb; a crash or hang stops the run)");
    run->add_option("--case-timeout", ra.case_timeout,
                    "seconds a case's worker may run before it is killed (default: scaled to the case)")
        ->check(CLI::Range(0.1, 1e6));
    run->add_flag("--test-corrupt-instance-transform", ra.test_corrupt_instance,
                  "test hook: shift instance 0 on the device side only, so the comparison must fail")
        ->group("");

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

    std::string baseline_input, baseline_dir, baseline_file;
    bool allow_failures = false;
    auto* base = app.add_subcommand("baseline", "Manage baselines");
    base->require_subcommand(1);
    auto* update = base->add_subcommand("update", "Write the baseline of a run, atomically");
    update->add_option("results", baseline_input, "results.json or run folder (default: reports/latest)");
    update->add_option("--baselines", baseline_dir, "baselines folder (default: baselines)");
    update->add_option("--output", baseline_file,
                       "baseline file (default: <baselines>/<device>-<driver>.json)");
    update->add_flag("--allow-failures", allow_failures, "accept a run with unexpected failures");
    std::vector<std::string> expect_failures;
    update->add_option("--expect-failure", expect_failures,
                       "CASE=REASON: record CASE as an expected failure with its reason (repeatable)");

    std::string curve_input, curve_case;
    auto* curve = app.add_subcommand(
        "curve",
        "Print a case's error-against-effort curves: the relative error of each timing's median "
        "after every repetition, with the time spent, to pick the cheapest --target-error/--time-budget");
    curve->add_option("results", curve_input, "results.json or run folder")->required();
    curve->add_option("--case", curve_case, "the case")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        return rc == 0 ? exit_ok : exit_input;
    }

    try {
        if (*devices) return cmd_devices();
        if (*validate) return cmd_validate(validate_files);
        if (*run) return cmd_run(ra);
        if (*rep) {
            auto runs = read_results(report_inputs);
            io::write_file_atomically(report_out, report::report_html(runs, nullptr));
            std::printf("wrote %s (%zu run(s))\n", report_out.c_str(), runs.size());
            return exit_ok;
        }
        if (*merge) {
            auto merged = report::merge_runs(read_results(merge_inputs));
            auto folder = report::write_report_folder(merge_reports, merged, nullptr);
            std::printf("merged %zu shard(s) into %s\n", merge_inputs.size(), folder.string().c_str());
            return exit_ok;
        }
        if (*update) {
            auto runs =
                read_results({baseline_input.empty() ? std::string("reports/latest") : baseline_input});
            const auto& r = runs.front();
            fs::path dir = baseline_dir.empty() ? fs::path("baselines") : fs::path(baseline_dir);
            fs::path path =
                baseline_file.empty() ? baseline::baseline_path(dir, r.device) : fs::path(baseline_file);
            baseline::Baseline existing;
            if (fs::exists(path)) {
                existing = baseline::read_baseline(path);
            } else {
                existing.baseline_key = r.device.baseline_key;
                existing.device = r.device;
            }
            for (const auto& e : expect_failures) {
                auto eq = e.find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == e.size())
                    throw std::runtime_error("--expect-failure " + e + ": expected CASE=REASON");
                existing.expected_failures[e.substr(0, eq)] = e.substr(eq + 1);
            }
            baseline::Baseline b = baseline::update_baseline(existing, r, allow_failures);
            baseline::write_baseline(b, path);
            std::printf("wrote %s (%zu case(s))\n", path.string().c_str(), b.cases.size());
            return exit_ok;
        }
        if (*curve) {
            auto runs = read_results({curve_input});
            for (const auto& c : runs.front().cases) {
                if (c.name != curve_case) continue;
                if (c.timings.empty())
                    std::printf("%s times nothing (check.timed is empty)\n", c.name.c_str());
                for (const auto& [metric, t] : c.timings) {
                    std::printf("%s: median %.6g s, 95%% interval [%.6g, %.6g], %zu samples, %.3g s spent\n",
                                metric.c_str(), t.median, t.ci_low, t.ci_high, t.samples.size(),
                                t.time_spent);
                    std::printf("  %11s %12s %15s\n", "repetitions", "time spent", "relative error");
                    for (const auto& p : t.error_curve)
                        std::printf("  %11u %11.3fs %14.2f%%\n", p.repetitions, p.time_spent,
                                    100.0 * p.relative_error);
                }
                return exit_ok;
            }
            std::fprintf(stderr, "asbench: %s has no case %s\n", curve_input.c_str(), curve_case.c_str());
            return exit_input;
        }
    } catch (const vk::VulkanError& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_input;
    }
    return exit_input;
}
