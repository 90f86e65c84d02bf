// Timing statistics of one timed operation: samples and what they say. No Vulkan, no JSON.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace asb::measure {

// One point of the error-against-effort curve: after `repetitions` samples and
// `time_spent` seconds, the relative error of the median was `relative_error`.
struct ErrorCurvePoint {
    uint32_t repetitions = 0;
    double time_spent = 0;
    double relative_error = 0;
};

// The statistics of a set of samples (seconds). Filled by summarize().
struct TimingStats {
    std::vector<double> samples;     // in the order measured, warm-ups excluded
    std::vector<uint32_t> outliers;  // indices into samples outside the Tukey fences (kept)
    uint32_t warmups = 0;
    double median = 0;
    double mad = 0;                  // median absolute deviation (unscaled)
    double ci_low = 0, ci_high = 0;  // 95% confidence interval of the median
    double relative_error = 0;       // (ci_high - ci_low) / 2 / median
    double time_spent = 0;           // seconds of wall time spent measuring, warm-ups included
    bool target_reached = false;     // relative_error <= target within the budget
    double cpu_wall_median = 0;      // CPU wall time around the same operation, median
    // Added by the measure stage:
    double ci_coverage = 0;  // exact coverage of [ci_low, ci_high]; below 0.95 with under 6 samples
    std::vector<ErrorCurvePoint> error_curve;  // measure_adaptively: one point per repetition from the min
};

}  // namespace asb::measure
