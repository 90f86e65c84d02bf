// Adaptive repetition: time an operation until the median is known well enough or the time
// budget is spent. The operation is a callable, so tests drive it with synthetic samples and a
// synthetic clock (the time spent is the sum of the samples' wall seconds, never a real clock).
#pragma once

#include <cstdint>
#include <functional>

#include "measure/statistics.hpp"
#include "measure/timing.hpp"

namespace asb::measure {

// One repetition of the timed operation.
struct Sample {
    double device_seconds = 0;    // from GPU timestamps: the statistic
    double cpu_wall_seconds = 0;  // wall time the repetition took on the CPU, submission included
};

struct RepeatOptions {
    uint32_t warmups = 1;                 // run first, excluded from the statistics, included in time_spent
    double target_relative_error = 0.02;  // stop once (ci_high - ci_low) / 2 / median <= this
    double time_budget_seconds = 2.0;     // stop once this much time (warm-ups included) is spent
    // Always taken, even past the budget, so that a 95% interval exists.
    uint32_t min_repetitions = static_cast<uint32_t>(min_samples_for_95_interval);
    uint32_t max_repetitions = 1000;  // stop here whatever the error
};

// Calls run_once options.warmups times, then repeatedly. After each repetition from
// min_repetitions on it appends a point to error_curve and stops when the relative error
// reaches the target (target_reached = true), the budget is spent, or max_repetitions is reached.
// Each call costs max(cpu_wall_seconds, device_seconds) of the budget. The result is
// summarize(device seconds) plus warmups, time_spent, target_reached, cpu_wall_median and
// error_curve. min_repetitions below 1 counts as 1; max_repetitions below min counts as min.
TimingStats measure_adaptively(const std::function<Sample()>& run_once, const RepeatOptions& options = {});

}  // namespace asb::measure
