// asbench run: select cases, open the device (in the persistent worker), check the baseline and
// the reports folder before any case runs, run the cases into the run's folder as they finish,
// compare with the baseline, and write the report.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <set>

#include "baseline/baseline.hpp"
#include "cli/stop_signal.hpp"
#include "cli/cmd_run.hpp"
#include "measure/repeat.hpp"
#include "cli/version.hpp"
#include "isolation/case_worker.hpp"
#include "isolation/test_hooks.hpp"
#include "report/progress.hpp"
#include "report/run_folder.hpp"
#include "runner/device_pool.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

std::string run_id_base(const result::DeviceIdentity& device, const std::string& shard) {
    const auto now = std::chrono::system_clock::now();
    const auto millis =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
    char suffix[8];
    std::snprintf(suffix, sizeof suffix, "%03lld", static_cast<long long>(millis));
    std::string id = utc_now("%Y%m%d-%H%M%S") + "-" + suffix + "-" + device.baseline_key;
    if (auto parsed = parse_shard(shard); parsed && parsed->second > 1)
        id += "-shard" + std::to_string(parsed->first) + "of" + std::to_string(parsed->second);
    return id;
}

// The baseline the run is compared with, read and checked before any case runs: the one named,
// or the committed one of this device and driver when it exists.
struct BaselineChoice {
    std::optional<baseline::Baseline> baseline;
    fs::path path;
};

BaselineChoice choose_baseline(const RunArgs& a, const result::DeviceIdentity& device) {
    BaselineChoice choice;
    if (a.no_baseline) return choice;
    choice.path = a.baseline.empty() ? baseline::baseline_path(baselines_dir(a.baselines_dir), device) : fs::path(a.baseline);
    std::error_code error;
    if (!fs::exists(choice.path, error)) {
        if (!a.baseline.empty()) throw baseline::BaselineError("--baseline " + a.baseline + ": no such file");
        return choice;
    }
    choice.baseline = baseline::read_baseline(choice.path);
    if (choice.baseline->baseline_key != device.baseline_key && !a.force_baseline)
        throw baseline::BaselineError(choice.path.string() + " is the baseline of \"" + choice.baseline->baseline_key +
                                      "\", and this run is of \"" + device.baseline_key +
                                      "\": comparing them would call every driver difference a regression "
                                      "(--force-baseline compares anyway)");
    return choice;
}

// Compares the run with the baseline and writes the changes into it (verdicts become regressed).
void compare_with(const BaselineChoice& choice, const LoadedCases& cases, bool device_is_cpu, result::RunResult& run) {
    if (!choice.baseline) return;
    baseline::apply_expected_failures(*choice.baseline, run);
    baseline::CompareOptions options;
    options.timing = measure::run_noise_options_for(device_is_cpu);
    for (const auto& [path, c] : cases)
        if (c.check.regression_threshold) options.case_thresholds[c.name] = *c.check.regression_threshold;
    const auto comparison = baseline::compare_with_baseline(*choice.baseline, run, options);
    baseline::record_changes(comparison, *choice.baseline, run);
    result::BaselineComparison summary;
    summary.baseline_key = choice.baseline->baseline_key;
    summary.path = choice.path.string();
    summary.runs = static_cast<uint32_t>(choice.baseline->runs.size());
    for (const auto& change : comparison.changes)
        summary.changes.push_back({change.case_name, std::string(baseline::to_string(change.kind)),
                                   baseline::describe(change), change.regressed,
                                   baseline::is_informative(change.kind)});
    run.baseline = std::move(summary);
}

// The changes on the console: each informative one with -v, else only what regressed, and the
// uninformative ones (cases a filter left out, timings without figures) counted in one line.
void print_changes(const result::RunResult& run, bool verbose) {
    if (!run.baseline) return;
    size_t uninformative = 0;
    for (const auto& change : run.baseline->changes) {
        if (!change.informative) ++uninformative;
        if (verbose || (change.informative && change.regression))
            std::printf("%s %s\n", change.regression ? "REGRESSION" : "change", change.text.c_str());
    }
    if (uninformative > 0 && !verbose)
        std::printf("%zu uninformative change(s) against %s (cases this run did not select, timings without figures "
                    "on one side): -v lists them, results.json keeps them\n",
                    uninformative, run.baseline->baseline_key.c_str());
}

isolation::WorkerOptions worker_options(const RunArgs& a, const runner::RunOptions& options, const fs::path& cache,
                                        const fs::path& spirv, const isolation::TestHooks& hooks) {
    isolation::WorkerOptions worker;
    worker.validation = a.validate;
    worker.device_selector = a.device;
    worker.cache_dir = cache;
    worker.spirv_dir = spirv;
    worker.run = options;
    worker.timeouts.time_budget_seconds = a.time_budget + std::max(a.warmup_seconds, measure::kGpuMinWarmupSeconds);
    if (a.validate) worker.timeouts.slowdown = 3;
    if (a.case_timeout > 0) worker.timeouts.fixed_seconds = a.case_timeout;
    worker.before_case = hooks.before_case;
    return worker;
}

std::string command_line(const RunArgs& a) {
    std::string text = "asbench run";
    for (const auto& c : a.cases) text += " " + c;
    text += " --tier " + a.tier;
    for (const auto& f : a.filters) text += " --filter '" + f + "'";
    if (!a.shard.empty()) text += " --shard " + a.shard;
    if (a.validate) text += " --validate";
    return text;
}

}  // namespace

int cmd_run(const RunArgs& a) {
    std::vector<std::string> errors;
    Selected selection = select_cases({a.cases, a.tier, a.filters, a.shard}, errors, true);
    if (!errors.empty()) {
        for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
        std::fprintf(stderr, "asbench: %zu error(s); nothing was run\n", errors.size());
        return exit_input;
    }
    for (const auto& [path, c] : selection.cases)
        for (const auto& w : c.load_warnings) std::fprintf(stderr, "%s\n", w.c_str());
    return run_selected(a, selection, command_line(a), nullptr);
}

int run_selected(const RunArgs& a, const Selected& selection, const std::string& command_line,
                 result::RunResult* finished) {
    const LoadedCases& selected = selection.cases;
    const fs::path spirv = spirv_dir(a.spirv_dir), cache = cache_dir(a.cache_dir);
    std::error_code error;
    if (!fs::is_directory(spirv, error)) {
        std::fprintf(stderr, "asbench: the compiled probes are missing: %s is not a folder (build the asb_spirv target, "
                             "or name the folder with --spirv-dir or ASBENCH_SPIRV_DIR)\n", spirv.c_str());
        return exit_device;
    }
    runner::RunOptions options;
    options.target_relative_error = a.target_error;
    options.time_budget_seconds = a.time_budget;
    options.min_warmup_seconds = a.warmup_seconds;
    options.strict = a.strict;
    options.require_all = a.require_all;
    options.memory_limit_bytes = static_cast<uint64_t>(a.memory_limit_mib * 1024 * 1024);
    options.cache_dir = cache;
    const isolation::TestHooks hooks = isolation::test_hooks();
    options.tamper_device_instances = hooks.tamper_device_instances;
    options.tamper_device_records = hooks.tamper_device_records;
    options.tamper_device_arguments = hooks.tamper_device_arguments;
    install_stop_handlers();  // before any worker exists, so none is orphaned by a ^C

    // Isolated, the parent never loads the driver: the persistent worker that runs the cases (a new
    // one after a case that cost it its life) names the device, and keeps it open for them.
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<runner::DevicePool> pool;
    std::unique_ptr<isolation::CaseWorker> case_worker;
    result::RunResult run;
    bool device_is_cpu = false;
    try {
        if (a.no_isolation) {
            pool = std::make_unique<runner::DevicePool>(a.validate, a.device, cache, spirv);
            run.device = runner::identity_of(pool->physical().caps);
            device_is_cpu = pool->physical().caps.is_cpu;
        } else {
            case_worker =
                std::make_unique<isolation::CaseWorker>(selected, worker_options(a, options, cache, spirv, hooks));
            const auto probe = case_worker->probe();
            run.device = probe.identity;
            device_is_cpu = probe.is_cpu;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }
    // Everything that could throw the results away later is checked now, before the first case.
    BaselineChoice baseline;
    try {
        baseline = choose_baseline(a, run.device);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s; nothing was run\n", e.what());
        return exit_input;
    }
    run.started_utc = utc_now("%Y-%m-%dT%H:%M:%SZ");
    run.run_id = run_id_base(run.device, a.shard);
    run.asbench_version = ASBENCH_VERSION;
    run.asbench_commit = build_commit();
    run.shard = selection.shard;
    run.command_line = command_line;
    std::optional<report::RunFolder> folder;
    try {
        folder = report::RunFolder::open(a.reports_dir.empty() ? fs::path("reports") : fs::path(a.reports_dir), run);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s; nothing was run\n", e.what());
        return exit_device;
    }

    const auto verbosity = a.quiet ? report::Verbosity::quiet : a.verbose ? report::Verbosity::verbose
                                                                          : report::Verbosity::normal;
    report::ProgressReporter progress(stdout, ::isatty(STDOUT_FILENO) != 0, verbosity);
    // A file under a case folder that cannot be read is an error of its own, in every output;
    // the other cases run.
    for (const auto& file : selection.unreadable) {
        result::CaseResult unreadable;
        unreadable.name = file.path.string();
        unreadable.file = file.path.string();
        unreadable.tier = a.tier;
        unreadable.verdict = result::Verdict::error;
        unreadable.reason = "the case file cannot be read: " + file.problem;
        run.cases.push_back(unreadable);
        try {
            folder->append(unreadable);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench: warning: %s (the case stays in this run's report)\n", e.what());
        }
        progress.case_finished(unreadable);
    }
    for (size_t i = 0; i < selected.size() && !stop_signal; ++i) {
        const auto& [path, c] = selected[i];
        progress.case_started(c.name, i, selected.size());
        bool case_interrupted = false;
        if (pool) {
            run.cases.push_back(isolation::run_case_guarded(c, path, *pool, options));
        } else {
            auto isolated = case_worker->run(i, stop_signal, [&progress] { progress.refresh(); });
            case_interrupted = isolated.interrupted;
            run.cases.push_back(std::move(isolated.result));
        }
        try {
            folder->append(run.cases.back());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench: warning: %s (the case stays in this run's report)\n", e.what());
        }
        progress.case_finished(run.cases.back());
        if (case_interrupted) break;
    }
    if (case_worker)
        if (auto teardown_problem = case_worker->finish()) std::fprintf(stderr, "asbench: %s\n", teardown_problem->c_str());
    run.complete = !stop_signal && run.cases.size() == selected.size() + selection.unreadable.size();
    if (stop_signal)
        std::fprintf(stderr, "asbench: interrupted by %s: %zu of %zu case(s) recorded; the report is marked incomplete\n",
                     isolation::describe_signal(stop_signal).c_str(), run.cases.size(),
                     selected.size() + selection.unreadable.size());
    run.duration_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    compare_with(baseline, selected, device_is_cpu, run);
    fs::path written;
    try {
        written = folder->finish(run);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s (the journal %s keeps every case)\n", e.what(),
                     (folder->path() / report::journal_file_name).c_str());
        return exit_device;
    }
    progress.finish(run, written);
    print_changes(run, verbosity == report::Verbosity::verbose);
    if (finished) *finished = run;
    return result::fails_run(run) ? exit_failed : exit_ok;
}

}  // namespace asb::cli
