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

// How the samples of a timing were taken (measure/repeat.hpp), recorded with them so that a
// reader knows what the number means.
struct TimingMethod {
    // "steady": repetitions back to back in submissions, after a warm-up; "isolated": one
    // repetition per submission after an idle pause; "single": one measurement, not repeated.
    std::string kind = "single";
    uint32_t repetitions_per_submission = 1;
    uint32_t submissions = 0;  // measured submissions (warm-up excluded)
    uint32_t warmup_submissions = 0;
    uint32_t warmup_repetitions = 0;
    double warmup_seconds = 0;
    bool settled = false;     // the warm-up ended because the median stopped falling, not at a limit
    // "steady": the median of each warm-up submission after the probe, in order (how the device
    // warmed up: a falling curve is a device raising its clocks).
    std::vector<double> warmup_medians;
    double idle_seconds = 0;  // "isolated": the pause before each repetition
    bool operator==(const TimingMethod&) const = default;
};

// The statistics of a set of samples (seconds). Filled by summarize().
struct TimingStats {
    std::vector<double> samples;     // in the order measured, warm-ups excluded
    std::vector<uint32_t> outliers;  // indices into samples outside the Tukey fences (kept)
    TimingMethod method;
    double median = 0;
    double mad = 0;                  // median absolute deviation (unscaled)
    double ci_low = 0, ci_high = 0;  // 95% confidence interval of the median
    double relative_error = 0;       // (ci_high - ci_low) / 2 / median
    double time_spent = 0;           // seconds of wall time spent measuring, warm-ups included
    bool target_reached = false;     // relative_error <= target within the budget
    double cpu_wall_median = 0;      // CPU wall time of a submission per repetition, median
    // Added by the measure stage:
    double ci_coverage = 0;  // exact coverage of [ci_low, ci_high]; below 0.95 with under 6 samples
    std::vector<ErrorCurvePoint> error_curve;  // one point per measured submission from the minimum on
};

}  // namespace asb::measure
