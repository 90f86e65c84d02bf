// Regressions against a baseline of several runs: a model of the noise BETWEEN runs, not only
// within one. No Vulkan, no JSON.
//
// Why. A test over the repetitions of one run (Mann-Whitney U of two runs' samples) sees only the
// noise inside each run. A machine's speed also moves between runs (clock and thermal state, other
// tenants, a VM's share of its host: this project's 2-core VM drifts 30-45% between minutes), so two
// unchanged runs differ by far more than their repetitions scatter, and the U test called most
// unchanged reruns regressions.
//
// The model. The log of a run's median is the metric's true log time plus a run effect, normal with
// variance tau^2 (between-run noise, which includes the run's own sampling error). From k baseline
// runs with log medians x_1..x_k (mean xbar, sample variance s^2 over k - 1 degrees of freedom) and
// a prior for the device class (tau0, with nu0 pseudo degrees of freedom: what is known of such
// machines before any run), tau^2 is estimated as
//     tau^2 = (nu0 tau0^2 + (k - 1) s^2) / (nu0 + k - 1),  with nu = nu0 + k - 1 degrees of freedom.
// A new run's log median y is then predicted as xbar with standard deviation
//     sigma = sqrt(tau^2 (1 + 1/k) + max(0, w_y^2 - mean w_r^2)),
// where w is a run's within-run standard error (from its 95% interval of the median): a run that
// measured less precisely than the baseline's runs widens the prediction. The shift d = y - xbar is
// judged with Student's t over nu degrees of freedom: a regression when d > 0, its two-sided p-value
// is below alpha, and exp(d) - 1 exceeds the practical threshold; an improvement likewise below.
//
// The false-positive rate per metric and run is at most alpha / 2 (regressions only) when tau0 is
// not below the true run-to-run noise; the priors per device class (cpu_run_noise, gpu_run_noise)
// come from measurements written beside them in the README.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "measure/statistics.hpp"

namespace asb::measure {

// One run's figure of one metric.
struct RunFigure {
    double median = 0;
    double ci_low = 0, ci_high = 0;  // 95% interval of the median
    uint64_t samples = 0;
};

struct RunNoisePrior {
    double relative_sd = 0.15;  // tau0: run-to-run standard deviation of log medians
    double degrees_of_freedom = 8;  // nu0
};

// The CPU prior is measured (README, "Regressions against a baseline"): 20 unchanged reruns of
// perf.grid_200k on lavapipe on a shared 2-core VM scattered by 7.2% (build) and 15.5% (trace).
// The GPU prior: three unchanged perf runs on an H200 scattered by 0.22% (median over 25
// metrics), 1.5% at most; 3%, twice the largest, leaves room for noisier GPUs and hosts.
inline constexpr RunNoisePrior cpu_run_noise{0.15, 8};
inline constexpr RunNoisePrior gpu_run_noise{0.03, 8};

struct RunNoiseOptions {
    RunNoisePrior prior = gpu_run_noise;
    double alpha = 0.01;                        // two-sided
    double relative_threshold = gpu_threshold;  // |exp(d) - 1| that matters
};

RunNoiseOptions run_noise_options_for(bool cpu_implementation);

struct RunChange {
    ChangeVerdict verdict = ChangeVerdict::insufficient_data;
    double relative_change = 0;      // exp(d) - 1: current median over the baseline runs' geometric mean
    double ci_low = 0, ci_high = 0;  // (1 - alpha) interval of relative_change
    double p_value = 1;              // two-sided
    double sigma = 0;                // predictive standard deviation of the log median
    double degrees_of_freedom = 0;
    double baseline_median = 0;      // geometric mean of the baseline runs' medians
    size_t baseline_runs = 0;
};

// insufficient_data when there is no baseline run or a median is not positive and finite.
RunChange compare_with_runs(const std::vector<RunFigure>& baseline, const RunFigure& current,
                            const RunNoiseOptions& options);

// The within-run standard error of a log median from its 95% interval (0 when the interval is empty).
double log_standard_error(const RunFigure& figure);

}  // namespace asb::measure
