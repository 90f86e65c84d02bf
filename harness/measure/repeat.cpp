#include "measure/repeat.hpp"

#include <algorithm>
#include <vector>

namespace asb::measure {
namespace {

double cost_of(const Sample& sample) {
    return std::max(sample.cpu_wall_seconds, sample.device_seconds);
}

}  // namespace

TimingStats measure_adaptively(const std::function<Sample()>& run_once, const RepeatOptions& options) {
    const uint32_t min_repetitions = std::max<uint32_t>(options.min_repetitions, 1);
    const uint32_t max_repetitions = std::max(options.max_repetitions, min_repetitions);

    double time_spent = 0;
    for (uint32_t warmup = 0; warmup < options.warmups; ++warmup) time_spent += cost_of(run_once());

    std::vector<double> device_seconds, cpu_wall_seconds;
    std::vector<double> sorted;  // device seconds kept sorted by insertion
    std::vector<ErrorCurvePoint> curve;
    bool target_reached = false;
    while (device_seconds.size() < max_repetitions) {
        Sample sample = run_once();
        time_spent += cost_of(sample);
        device_seconds.push_back(sample.device_seconds);
        cpu_wall_seconds.push_back(sample.cpu_wall_seconds);
        sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), sample.device_seconds),
                      sample.device_seconds);
        if (device_seconds.size() < min_repetitions) continue;

        double relative_error = relative_error_of_sorted(sorted);
        curve.push_back({static_cast<uint32_t>(device_seconds.size()), time_spent, relative_error});
        if (relative_error <= options.target_relative_error) {
            target_reached = true;
            break;
        }
        if (time_spent >= options.time_budget_seconds) break;
    }

    TimingStats stats = summarize(std::move(device_seconds));
    stats.warmups = options.warmups;
    stats.time_spent = time_spent;
    stats.target_reached = target_reached;
    stats.cpu_wall_median = median_of(std::move(cpu_wall_seconds));
    stats.error_curve = std::move(curve);
    return stats;
}

}  // namespace asb::measure
