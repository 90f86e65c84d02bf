// asbench baseline update: a baseline made of one or more runs, or runs appended to one.
#include <cstdio>

#include "baseline/baseline.hpp"
#include "cli/cmd_run.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

int cmd_baseline_update(const BaselineUpdateArgs& args) {
    const std::vector<std::string> inputs = args.runs.empty() ? std::vector<std::string>{"reports/latest"} : args.runs;
    const auto runs = read_runs(inputs);
    const auto& newest = runs.back();
    const fs::path dir = args.baselines_dir.empty() ? fs::path("baselines") : fs::path(args.baselines_dir);
    const fs::path path = args.output.empty() ? baseline::baseline_path(dir, newest.device) : fs::path(args.output);
    baseline::Baseline existing;
    std::error_code error;
    if (fs::exists(path, error)) {
        existing = baseline::read_baseline(path);
    } else {
        if (args.append) throw baseline::BaselineError("--append: " + path.string() + " does not exist yet");
        existing.baseline_key = newest.device.baseline_key;
        existing.device = newest.device;
    }
    for (const auto& e : args.expect_failures) {
        const auto eq = e.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == e.size())
            throw std::invalid_argument("--expect-failure " + e + ": expected CASE=REASON");
        existing.expected_failures[e.substr(0, eq)] = e.substr(eq + 1);
    }
    baseline::UpdateOptions options;
    options.allow_unexpected_failures = args.allow_failures;
    options.append = args.append;
    const baseline::Baseline updated = baseline::update_baseline(existing, runs, options);
    baseline::write_baseline(updated, path);
    std::printf("wrote %s (%zu case(s), %zu run(s))\n", path.c_str(), updated.cases.size(), updated.runs.size());
    return exit_ok;
}

}  // namespace asb::cli
