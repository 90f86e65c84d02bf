// asbench compare: A against B on this machine, now. The same cases run in two workers (two
// devices, two drivers through VK_DRIVER_FILES, two environments or cgroups); their timed
// metrics are measured in interleaved rounds (isolation/interleave.hpp), and each metric's ratio
// B/A gets an interval and a verdict. The run folder holds side B's results (with the comparison:
// results.json "ab") and side A's in a/results.json; B's slower metrics are regressions.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>

#include "cli/stop_signal.hpp"
#include "cli/cmd_run.hpp"
#include "measure/repeat.hpp"
#include "cli/version.hpp"
#include "isolation/interleave.hpp"
#include "isolation/test_hooks.hpp"
#include "io/atomic_file.hpp"
#include "report/run_folder.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

std::vector<std::pair<std::string, std::string>> parse_environment(const std::vector<std::string>& pairs,
                                                                   const char* option, std::vector<std::string>& errors) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& p : pairs) {
        const auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0)
            errors.push_back(std::string(option) + " " + p + ": expected NAME=VALUE");
        else
            out.emplace_back(p.substr(0, eq), p.substr(eq + 1));
    }
    return out;
}

std::string side_label(const std::string& name, const std::string& device,
                       const std::vector<std::pair<std::string, std::string>>& environment, const fs::path& cgroup) {
    if (!name.empty()) return name;
    std::string label = device.empty() ? "default device" : "device " + device;
    for (const auto& [k, v] : environment) label += " " + k + "=" + v;
    if (!cgroup.empty()) label += " cgroup " + cgroup.string();
    return label;
}

// B's metrics that differ from A's beyond the threshold, as changes of B's cases.
void record_ab_changes(result::RunResult& b) {
    for (const auto& m : b.ab->metrics) {
        if (m.verdict != "slower" && m.verdict != "faster") continue;
        for (auto& c : b.cases) {
            if (c.name != m.case_name) continue;
            result::MetricChange change;
            change.metric = m.metric;
            change.regression = m.verdict == "slower";
            change.against = "A: " + b.ab->a_label;
            change.model = "interleaved A/B, " + std::to_string(m.rounds) + " rounds";
            change.baseline = m.a_median;
            change.current = m.b_median;
            change.relative_change = m.ratio - 1;
            change.ci_low = m.ci_low - 1;
            change.ci_high = m.ci_high - 1;
            change.confidence = b.ab->confidence;
            change.threshold = b.ab->threshold;
            c.changes.push_back(change);
        }
    }
    for (auto& c : b.cases) c.verdict = result::with_regressions(c.verdict, c.changes);
}

void print_ratios(const result::AbComparison& ab) {
    std::printf("B/A: B = %s, A = %s (%.3g%% intervals, threshold %.3g%%)\n", ab.b_label.c_str(), ab.a_label.c_str(),
                100 * ab.confidence, 100 * ab.threshold);
    for (const auto& m : ab.metrics)
        std::printf("  %-40s %-28s %.4f [%.4f, %.4f] %3u rounds  %s\n", m.case_name.c_str(), m.metric.c_str(), m.ratio,
                    m.ci_low, m.ci_high, m.rounds, m.verdict.c_str());
}

}  // namespace

int cmd_compare(const CompareArgs& a) {
    std::vector<std::string> errors;
    LoadedCases selected = select_cases({a.cases, a.tier, a.filters, a.shard}, errors).cases;
    isolation::WorkerOptions side_a, side_b;
    side_a.environment = parse_environment(a.a_env, "--a-env", errors);
    side_b.environment = parse_environment(a.b_env, "--b-env", errors);
    if (!errors.empty()) {
        for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
        std::fprintf(stderr, "asbench: %zu error(s); nothing was run\n", errors.size());
        return exit_input;
    }
    const fs::path spirv = spirv_dir(a.spirv_dir), cache = cache_dir(a.cache_dir);
    for (auto* side : {&side_a, &side_b}) {
        side->cache_dir = cache;
        side->spirv_dir = spirv;
        side->run.target_relative_error = a.target_error;
        side->run.time_budget_seconds = a.time_budget;
        side->run.min_warmup_seconds = a.warmup_seconds;
        side->run.strict = a.strict;
        side->run.cache_dir = cache;
        side->timeouts.time_budget_seconds = a.time_budget + std::max(a.warmup_seconds, measure::kGpuMinWarmupSeconds);
        side->timeouts.seconds_per_timed_metric = 10 + 4 * a.time_budget;  // both sides' rounds, in turn
        side->interleaved = true;
        side->rewarm_submissions = a.rewarm;
    }
    side_a.device_selector = a.a_device;
    side_b.device_selector = a.b_device;
    side_a.cgroup = a.a_cgroup;
    side_b.cgroup = a.b_cgroup;
    measure::InterleavedOptions options;
    options.confidence = a.confidence;
    options.relative_threshold = a.threshold;
    options.target_half_width = a.target_error;
    options.max_rounds = a.max_rounds;
    options.blocks = a.blocks;
    options.rounds_per_block = a.rounds_per_block;

    install_stop_handlers();
    const auto start = std::chrono::steady_clock::now();
    isolation::Interleaver interleaver(selected, side_a, side_b, options, 2 * a.time_budget);
    result::RunResult run_a, run_b;
    try {
        const auto [probe_a, probe_b] = interleaver.probe();
        run_a.device = probe_a.identity;
        run_b.device = probe_b.identity;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }
    result::AbComparison ab;
    ab.a_label = side_label(a.a_name, a.a_device, side_a.environment, side_a.cgroup);
    ab.b_label = side_label(a.b_name, a.b_device, side_b.environment, side_b.cgroup);
    ab.a_device = run_a.device;
    ab.confidence = a.confidence;
    ab.threshold = a.threshold;
    for (auto* run : {&run_a, &run_b}) {
        run->started_utc = utc_now("%Y-%m-%dT%H:%M:%SZ");
        run->asbench_version = ASBENCH_VERSION;
        run->asbench_commit = build_commit();
        run->command_line = "asbench compare (side " + std::string(run == &run_a ? "A: " + ab.a_label : "B: " + ab.b_label) + ")";
    }
    run_b.run_id = utc_now("%Y%m%d-%H%M%S") + "-ab-" + run_b.device.baseline_key;
    std::optional<report::RunFolder> folder;
    try {
        folder = report::RunFolder::open(a.reports_dir.empty() ? fs::path("reports") : fs::path(a.reports_dir), run_b);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s; nothing was run\n", e.what());
        return exit_device;
    }
    run_a.run_id = run_b.run_id + "-a";
    ab.a_run_id = run_a.run_id;
    for (size_t i = 0; i < selected.size() && !stop_signal; ++i) {
        auto done = interleaver.run(i, stop_signal);
        if (done.interrupted) break;
        if (!done.diverged.empty())
            std::fprintf(stderr, "asbench: %s: %s; its metrics are not compared\n", selected[i].second.name.c_str(),
                         done.diverged.c_str());
        std::printf("[%zu/%zu] %s: A %s, B %s\n", i + 1, selected.size(), selected[i].second.name.c_str(),
                    std::string(result::to_string(done.a.result.verdict)).c_str(),
                    std::string(result::to_string(done.b.result.verdict)).c_str());
        run_a.cases.push_back(std::move(done.a.result));
        run_b.cases.push_back(std::move(done.b.result));
        folder->append(run_b.cases.back());
        ab.metrics.insert(ab.metrics.end(), done.metrics.begin(), done.metrics.end());
    }
    if (auto problem = interleaver.finish()) std::fprintf(stderr, "asbench: %s\n", problem->c_str());
    const bool complete = !stop_signal && run_b.cases.size() == selected.size();
    run_a.complete = run_b.complete = complete;
    run_a.duration_seconds = run_b.duration_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run_b.ab = ab;
    record_ab_changes(run_b);
    try {
        io::write_file_atomically(folder->path() / "a" / "results.json", report::results_to_json(run_a));
        folder->finish(run_b);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "asbench: %s\n", e.what());
        return exit_device;
    }
    print_ratios(*run_b.ab);
    std::printf("Report: %s (side A: %s)\n", folder->path().c_str(), (folder->path() / "a" / "results.json").c_str());
    bool failed = !complete;
    for (const auto* run : {&run_a, &run_b})
        for (const auto& c : run->cases) failed = failed || result::fails_run(c.verdict);
    return failed ? exit_failed : exit_ok;
}

}  // namespace asb::cli
