// asbench fuzz: open the device in an isolated worker, run the baseline's expected failures once
// (to know the known bugs by their symptoms), then the campaign (fuzz/campaign.hpp): batches of
// generated cases, each batch in a fresh persistent worker, so that crashes and hangs are
// findings too, and shrinking through the same runner.
#include "cli/stop_signal.hpp"
#include "cli/cmd_fuzz.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>

#include "baseline/baseline.hpp"
#include "cli/cli.hpp"
#include "cli/fuzz_output.hpp"
#include "cli/validators.hpp"
#include "fuzz/campaign.hpp"
#include "isolation/case_worker.hpp"
#include "isolation/test_hooks.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

// Runs cases in a worker of their own (one per call: the worker forks with the cases it is given).
class WorkerRunner {
  public:
    WorkerRunner(isolation::WorkerOptions options, fs::path case_folder)
        : options_(std::move(options)), folder_(std::move(case_folder)) {}

    isolation::DeviceProbe probe() {
        const LoadedCases none;
        isolation::CaseWorker worker(none, options_);
        auto found = worker.probe();
        worker.finish();
        return found;
    }

    std::vector<result::CaseResult> run(const std::vector<model::Case>& cases,
                                        const std::function<bool(const result::CaseResult&)>& stop_at) {
        LoadedCases loaded;
        for (const auto& c : cases) loaded.emplace_back(folder_ / (c.name + ".json"), c);
        std::vector<result::CaseResult> out;
        if (loaded.empty()) return out;
        isolation::CaseWorker worker(loaded, options_);
        for (size_t i = 0; i < loaded.size() && !stop_signal; ++i) {
            auto isolated = worker.run(i, stop_signal, {});
            if (isolated.interrupted) break;
            for (const auto& b : isolated.result.batches) rays_ += b.rays_checked;
            if (!isolated.result.validation_messages.empty()) {
                ++validation_cases_;
                if (validation_examples_.size() < max_validation_examples)
                    validation_examples_.push_back(isolated.result.name + ": " +
                                                   isolated.result.validation_messages.front());
            }
            out.push_back(std::move(isolated.result));
            if (stop_at && stop_at(out.back())) break;
        }
        if (auto problem = worker.finish()) std::fprintf(stderr, "asbench fuzz: %s\n", problem->c_str());
        return out;
    }
    uint64_t validation_cases() const { return validation_cases_; }
    // The first message of each case that had one, at most max_validation_examples of them.
    const std::vector<std::string>& validation_examples() const { return validation_examples_; }
    static constexpr size_t max_validation_examples = 20;

  private:
    isolation::WorkerOptions options_;
    fs::path folder_;
    uint64_t rays_ = 0, validation_cases_ = 0;
    std::vector<std::string> validation_examples_;
};

// The baseline's expected failures, run once: their symptoms and features.
std::vector<fuzz::KnownFailure> known_failures(const FuzzArgs& a, const result::DeviceIdentity& device,
                                               WorkerRunner& runner, std::string& note) {
    std::vector<fuzz::KnownFailure> known;
    if (a.no_baseline) {
        note = "no baseline (--no-baseline): every finding counts as new";
        return known;
    }
    const fs::path path = a.baseline.empty() ? baseline::baseline_path(baselines_dir(a.baselines_dir), device)
                                             : fs::path(a.baseline);
    std::error_code error;
    if (!fs::exists(path, error)) {
        if (!a.baseline.empty()) throw baseline::BaselineError("--baseline " + a.baseline + ": no such file");
        note = "no baseline for " + device.baseline_key + ": every finding counts as new";
        return known;
    }
    const auto base = baseline::read_baseline(path);
    if (base.expected_failures.empty()) {
        note = path.string() + " lists no expected failure";
        return known;
    }
    std::vector<std::string> errors, names;
    for (const auto& [name, reason] : base.expected_failures) names.push_back(name);
    const auto selected = select_cases({a.cases_dir.empty() ? std::vector<std::string>{} : std::vector{a.cases_dir},
                                        "all", names, ""},
                                       errors);
    if (!errors.empty()) throw std::runtime_error("the expected failures' cases: " + errors.front());
    std::vector<model::Case> cases;
    for (const auto& [file, c] : selected.cases) cases.push_back(c);
    const auto results = runner.run(cases, {});
    for (size_t i = 0; i < results.size(); ++i) {
        fuzz::KnownFailure k;
        k.case_name = cases[i].name;
        k.reason = base.expected_failures.at(cases[i].name);
        k.symptoms = fuzz::symptoms_of(results[i]);
        k.features = fuzz::case_features(cases[i]);
        known.push_back(std::move(k));
    }
    note = std::to_string(known.size()) + " expected failure(s) of " + path.string() + " run to know them by symptom";
    return known;
}

uint64_t clock_seed() {
    return static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch().count() / 1000) % 1000000000;
}

}  // namespace

CLI::App* add_fuzz_command(CLI::App& app, FuzzArgs& a) {
    auto* fuzz = app.add_subcommand(
        "fuzz", "Run random valid cases against the reference; shrink each failure to a minimal case file");
    fuzz->add_option("--device", a.device, "device index or name substring (default: lavapipe when present)");
    fuzz->add_option("--seconds", a.seconds, "wall-clock budget, shrinking included")
        ->check(finite_range(1, 7 * 24 * 3600.0))
        ->capture_default_str();
    fuzz->add_option("--seed", a.seed, "the first case's seed; case i has seed + i (default: from the clock)");
    fuzz->add_option("--cases", a.cases, "run exactly this many cases (deterministic: no deadline; --seconds is ignored)")
        ->check(CLI::Range(uint64_t{1}, uint64_t{1} << 40));
    fuzz->add_option("--out", a.out, "output folder (default: reports/fuzz-<utc>-<seed>)");
    fuzz->add_flag("--validate", a.validate, "run under VK_LAYER_KHRONOS_validation; every message is a finding");
    fuzz->add_option("--baseline", a.baseline, "baseline whose expected failures are the known bugs");
    fuzz->add_flag("--no-baseline", a.no_baseline, "know no bug: every finding is new");
    fuzz->add_option("--baselines", a.baselines_dir, "baselines folder");
    fuzz->add_option("--cases-dir", a.cases_dir, "where the expected failures' cases are (default: the cases folder)");
    fuzz->add_option("--cache-dir", a.cache_dir, "pipeline cache (reference results of fuzz cases are not cached)");
    fuzz->add_option("--spirv-dir", a.spirv_dir, "compiled probes");
    fuzz->add_option("--batch", a.batch, "cases per worker process")->check(CLI::Range(size_t{1}, size_t{4096}))->capture_default_str();
    fuzz->add_option("--max-shrink-candidates", a.max_shrink_candidates, "candidates judged per finding at most")
        ->check(CLI::Range(size_t{1}, size_t{1} << 30))
        ->capture_default_str();
    fuzz->add_option("--case-timeout", a.case_timeout, "seconds a case's worker may run (default: scaled to the case)")
        ->check(finite_range(0.1, 1e6));
    auto& g = a.generate;
    fuzz->add_option("--max-geometries", g.max_geometries, "per case")->check(CLI::Range(1u, 16u))->capture_default_str();
    fuzz->add_option("--max-primitives", g.max_primitives, "per geometry")->check(CLI::Range(1u, 4096u))->capture_default_str();
    fuzz->add_option("--max-blases", g.max_blases, "per case")->check(CLI::Range(1u, 16u))->capture_default_str();
    fuzz->add_option("--max-instances", g.max_instances, "per case")->check(CLI::Range(1u, 4096u))->capture_default_str();
    fuzz->add_option("--max-batches", g.max_batches, "ray batches per case")->check(CLI::Range(1u, 8u))->capture_default_str();
    fuzz->add_option("--max-rays", g.max_rays, "per batch")->check(CLI::Range(1u, 65536u))->capture_default_str();
    const auto weight = finite_range(0, 1);
    fuzz->add_option("--aabb-weight", g.aabb_weight, "chance a geometry is AABBs")->check(weight)->capture_default_str();
    fuzz->add_option("--inactive-weight", g.inactive_weight, "chance a primitive is inactive (NaN)")->check(weight)->capture_default_str();
    fuzz->add_option("--degenerate-weight", g.degenerate_weight, "chance a primitive is degenerate")->check(weight)->capture_default_str();
    fuzz->add_option("--layout-weight", g.layout_weight, "chance of each of stride, offset, firstVertex, short count")->check(weight)->capture_default_str();
    fuzz->add_option("--transform-weight", g.transform_weight, "chance of a geometry transform")->check(weight)->capture_default_str();
    fuzz->add_option("--format-weight", g.odd_format_weight, "chance of a vertex format other than R32G32B32_SFLOAT")->check(weight)->capture_default_str();
    fuzz->add_option("--step-weight", g.step_weight, "chance of each of compaction, serialization, update, TLAS frame")->check(weight)->capture_default_str();
    fuzz->add_option("--ray-flag-weight", g.ray_flag_weight, "chance a batch has ray flags")->check(weight)->capture_default_str();
    fuzz->add_option("--ray-query-weight", g.ray_query_weight, "chance a case is traced with ray queries too")->check(weight)->capture_default_str();
    return fuzz;
}

int cmd_fuzz(const FuzzArgs& a) {
    const uint64_t seed = a.seed.value_or(clock_seed());
    const fs::path spirv = spirv_dir(a.spirv_dir), cache = cache_dir(a.cache_dir);
    std::error_code error;
    if (!fs::is_directory(spirv, error)) {
        std::fprintf(stderr, "asbench: the compiled probes are missing: %s is not a folder\n", spirv.c_str());
        return exit_device;
    }
    const fs::path out = a.out.empty() ? fs::path("reports") / ("fuzz-" + utc_now("%Y%m%d-%H%M%S") + "-" + std::to_string(seed))
                                       : fs::path(a.out);
    fs::create_directories(out / "findings", error);
    if (error) {
        std::fprintf(stderr, "asbench: cannot create %s: %s\n", (out / "findings").c_str(), error.message().c_str());
        return exit_input;
    }
    install_stop_handlers();

    isolation::WorkerOptions worker;
    worker.validation = a.validate;
    worker.device_selector = a.device;
    worker.cache_dir = cache;  // the pipeline cache; run.cache_dir stays empty: fuzz cases are never seen twice
    worker.spirv_dir = spirv;
    worker.run.time_budget_seconds = 0;
    const isolation::TestHooks hooks = isolation::test_hooks();
    worker.run.tamper_device_instances = hooks.tamper_device_instances;
    worker.before_case = hooks.before_case;
    worker.timeouts.time_budget_seconds = 0;
    if (a.validate) worker.timeouts.slowdown = 3;
    if (a.case_timeout > 0) worker.timeouts.fixed_seconds = a.case_timeout;
    WorkerRunner runner(worker, out / "cases");

    FuzzReport report;
    report.seed = seed;
    report.command_line = "asbench fuzz --seed " + std::to_string(seed) +
                          (a.cases ? " --cases " + std::to_string(a.cases) : " --seconds " + std::to_string(a.seconds)) +
                          (a.validate ? " --validate" : "");
    try {
        const auto probe = runner.probe();
        report.device = probe.identity;
        std::printf("asbench fuzz: %s, seed %llu, %s\n", report.device.name.c_str(), static_cast<unsigned long long>(seed),
                    a.cases ? (std::to_string(a.cases) + " cases").c_str() : (std::to_string(a.seconds) + " s").c_str());
        report.known = known_failures(a, report.device, runner, report.known_note);
        std::printf("asbench fuzz: %s\n", report.known_note.c_str());
    } catch (const baseline::BaselineError& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_input;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }

    fuzz::CampaignOptions options;
    options.seed = seed;
    options.seconds = a.seconds;
    options.max_cases = a.cases;
    options.batch = a.batch;
    options.generate = a.generate;
    options.shrink.max_candidates = a.max_shrink_candidates;
    options.known = report.known;
    options.log = [](const std::string& line) {
        std::printf("asbench fuzz: %s\n", line.c_str());
        std::fflush(stdout);
    };
    report.started_utc = utc_now("%Y-%m-%dT%H:%M:%SZ");
    report.campaign = fuzz::run_campaign(
        options, [&runner](const auto& cases, const auto& stop_at) { return runner.run(cases, stop_at); },
        [] { return stop_signal != 0; });
    report.validation_cases = runner.validation_cases();
    report.validation_examples = runner.validation_examples();
    try {
        write_fuzz_outputs(out, report);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }
    print_fuzz_summary(out, report);
    bool new_finding = false;
    for (const auto& f : report.campaign.findings) new_finding = new_finding || !f.known_as;
    return new_finding || !report.campaign.complete ? exit_failed : exit_ok;
}

}  // namespace asb::cli
