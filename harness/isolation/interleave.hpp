// A against B on one machine, now: the same cases in two workers (two devices, two ICDs through
// VK_DRIVER_FILES, two environments or cgroups), their timed metrics measured in rounds taken in
// turn, A B B A A B ..., with only one worker working at any moment, so that the machine's drift
// moves both sides alike. Each metric's ratio B/A comes from the rounds' log ratios
// (measure/interleaved.hpp); both sides' results are judged by the reference as in any run.
#pragma once

#include <csignal>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "isolation/case_worker.hpp"
#include "measure/interleaved.hpp"

namespace asb::isolation {

struct InterleavedCase {
    IsolatedCase a, b;  // the first block's results (each block runs the whole case)
    std::vector<result::AbMetric> metrics;
    std::string diverged;  // non-empty when the sides did not time the same metrics, or a block's verdict differed
    bool interrupted = false;
};

class Interleaver {
  public:
    // `metric_seconds`: the wall time a metric's rounds may take, both sides together.
    Interleaver(const std::vector<std::pair<std::filesystem::path, model::Case>>& cases, const WorkerOptions& a,
                const WorkerOptions& b, const measure::InterleavedOptions& options, double metric_seconds);

    std::pair<DeviceProbe, DeviceProbe> probe();
    InterleavedCase run(size_t index, const volatile std::sig_atomic_t& stop_requested);
    std::optional<std::string> finish();

  private:
    // The log ratios of one metric's rounds in each block, and the sides' medians.
    struct MetricRounds {
        std::vector<std::vector<double>> blocks;
        std::vector<double> a_medians, b_medians;
    };
    // One block: the case from the start on a fresh pair of workers, every metric's rounds.
    void run_block(size_t index, size_t block, InterleavedCase& out, std::vector<std::string>& order,
                   std::map<std::string, MetricRounds>& rounds, const volatile std::sig_atomic_t& stop_requested);
    // Rounds of one metric: a block's fixed number, or (one block) until the ratio is known well
    // enough or its time is spent.
    void next_rounds(Turn& a, Turn& b, MetricRounds& metric, const volatile std::sig_atomic_t& stop_requested);

    const std::vector<std::pair<std::filesystem::path, model::Case>>& cases_;
    CaseWorker a_, b_;
    measure::InterleavedOptions options_;
    double metric_seconds_;
};

}  // namespace asb::isolation
