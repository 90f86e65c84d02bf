// How a timed operation is repeated: in the steady state (repetitions back to back in one
// submission, after a warm-up that runs until the device stops getting faster), or isolated (one
// repetition per submission after an idle pause). The operation is a callable, so tests drive it
// with synthetic samples and a synthetic clock: the time spent is the sum of what the submissions
// report, never a real clock.
//
// Why the steady state. A GPU lowers its clocks within milliseconds of going idle and raises them
// again over tens to hundreds of milliseconds of load; one operation per submission, with the CPU
// recording, submitting and waiting between them, times a device that is never warm. Repetitions
// recorded back to back into one command buffer (each between two timestamps, with the barrier
// that valid usage needs between them) keep it busy, and the warm-up runs until successive
// submissions stop getting faster, so the samples are of the device at its working speed: the
// same speed a back-to-back loop of the same commands, or Google Benchmark's loop, sees.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "measure/statistics.hpp"
#include "measure/timing.hpp"

namespace asb::measure {

// One submission of `repetitions` repetitions of the operation: each repetition's device seconds
// (GPU timestamps), in order, and the CPU wall seconds of the whole submission (recording,
// submitting and waiting).
struct Submission {
    std::vector<double> device_seconds;
    double cpu_wall_seconds = 0;
    // How long the device had been kept busy, back to back, when this submission ended, earlier
    // work of the process included (vk::Device::busy_streak_seconds); negative: not known, and the
    // warm-up counts only its own submissions.
    double busy_streak_seconds = -1;
};
using Submit = std::function<Submission(uint32_t repetitions)>;
// The cross-check of a Submit: `repetitions` repetitions in one submission with one timestamp
// before the first and one after the last; the mean device seconds per repetition. Empty where the
// operation is not the device's (the CPU reference).
using PlainLoop = std::function<double(uint32_t repetitions)>;

struct RepeatOptions {
    double target_relative_error = 0.02;  // stop once (ci_high - ci_low) / 2 / median <= this
    double time_budget_seconds = 2.0;     // stop once this much time (warm-up included) is spent
    // Always taken, even past the budget, so that a 95% interval exists.
    uint32_t min_repetitions = static_cast<uint32_t>(min_samples_for_95_interval);
    uint32_t max_repetitions = 1000;  // measured repetitions, whatever the error
    // Repetitions per submission: enough for about this much device time, from the first
    // repetition's, between 1 and max_repetitions_per_submission.
    double submission_seconds = 0.025;
    uint32_t max_repetitions_per_submission = 64;
    // The warm-up ends at the first submission whose median is not faster than the previous one's
    // by more than settle_tolerance (relative), or at its limits: max_warmup_submissions, or
    // max_warmup_fraction of the time budget.
    double settle_tolerance = 0.02;
    uint32_t max_warmup_submissions = 20;
    double max_warmup_fraction = 0.5;
    // The warm-up also lasts until the device has been busy this long (the last submission's
    // busy_streak_seconds where known, else the warm-up's own cost), whatever the settle test, the
    // submission count and the budget say: a GPU that raises its clocks only after hundreds of
    // milliseconds of load shows flat medians until it does (README, "Measurement"). Work just
    // before, such as the previous metric's, counts: one warm-up serves the metrics that follow it.
    double min_warmup_seconds = 0;
};

// The default of RepeatOptions::min_warmup_seconds for a device class: none on a CPU
// implementation (no clocks to raise), kGpuMinWarmupSeconds on a GPU.
inline constexpr double kGpuMinWarmupSeconds = 0.5;
double default_min_warmup_seconds(bool cpu_implementation);

// The warm-up of the steady state: one repetition alone (the probe, which sizes the submissions),
// then submissions of that size until the median settles. Returns the method so far (kind
// "steady", repetitions_per_submission, the warm-up's counts and seconds, settled).
TimingMethod warm_up(const Submit& submit, const RepeatOptions& options = {});

// Steady state: one repetition alone (the probe, which sizes the submissions and is the first
// warm-up), warm-up submissions until the median settles, then measured submissions until the
// relative error reaches the target (target_reached), the budget is spent, or max_repetitions
// are measured. Each submission costs max(cpu_wall_seconds, sum of its device seconds). The
// result is summarize(measured device seconds) with time_spent, target_reached, cpu_wall_median
// (the CPU wall time of a submission divided by its repetitions, median), error_curve (one point
// per measured submission from min_repetitions on) and method (kind "steady").
TimingStats measure_steady(const Submit& submit, const RepeatOptions& options = {});

// Isolated: before each repetition the device idles for `idle_seconds` (idle(seconds) waits;
// tests pass a synthetic one), then one repetition runs alone in its submission; repeated like
// measure_steady's submissions, with no warm-up (the cold start is the point). method.kind
// "isolated". The idle time counts against the budget.
TimingStats measure_isolated(const Submit& submit, double idle_seconds, const std::function<void(double)>& idle,
                             const RepeatOptions& options = {});

// One measurement, not repeated (a step the case does not time): method.kind "single".
TimingStats single_measurement(double device_seconds, double cpu_wall_seconds);

}  // namespace asb::measure
