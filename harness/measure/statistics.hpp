// Distribution-free statistics of timing samples: the median with its 95% confidence interval
// from binomial order statistics, the MAD, Tukey-fence outliers, the Mann-Whitney U test with
// the Hodges-Lehmann shift, and the regression verdict built on them. No Vulkan, no JSON.
//
// Confidence interval of the median. For n samples sorted x_(1) <= ... <= x_(n), the interval
// [x_(k), x_(n-k+1)] contains the true median with probability 1 - 2 P(B <= k-1), B ~ Bin(n, 1/2),
// whatever the distribution (continuous). k is the largest rank whose coverage is still >= 95%.
// For n <= exact_binomial_limit the binomial is summed exactly; above it the normal approximation
// of the binomial picks k. The smallest n with a 95% interval is 6 ([x_(1), x_(6)], coverage
// 1 - 2/64 = 96.9%). BELOW 6 SAMPLES no 95% interval exists: summarize() then reports the widest
// interval there is, [min, max], with its true (lower) coverage in ci_coverage, and sets
// relative_error to +infinity, so that no target is ever reached and compare_timings() answers
// insufficient_data. With no samples at all every statistic is 0 and relative_error is +infinity.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "measure/timing.hpp"

namespace asb::measure {

inline constexpr double confidence_95 = 0.95;
inline constexpr size_t min_samples_for_95_interval = 6;
inline constexpr size_t exact_binomial_limit = 1000;

// P(B <= k) for B ~ Bin(n, p), summed exactly in log space (any n this program meets).
double binomial_cdf(uint64_t k, uint64_t n, double p);

// Smallest k with P(B <= k) >= q, B ~ Bin(n, p): the q-quantile of the binomial.
uint64_t binomial_quantile(double q, uint64_t n, double p);

enum class IntervalMethod { automatic, exact_binomial, normal_approximation };

// The ranks (1-based, into the sorted samples) bounding the confidence interval of the median.
struct MedianInterval {
    bool exists = false;                    // false: fewer samples than an interval at this confidence needs
    size_t lower_rank = 0, upper_rank = 0;  // upper_rank = n - lower_rank + 1
    double coverage = 0;                    // 1 - 2 P(B <= lower_rank - 1)
};
MedianInterval median_interval_ranks(size_t n, double confidence = confidence_95,
                                     IntervalMethod method = IntervalMethod::automatic);

// Median of the values (copied; mean of the two middle ones for even n). 0 for none.
double median_of(std::vector<double> values);

// Linear-interpolation quantile (Hyndman-Fan type 7) of sorted values, q in [0, 1].
double quantile_of_sorted(const std::vector<double>& sorted, double q);

// Fills samples, median, MAD, ci_low/high, ci_coverage, relative_error, outliers (indices of
// samples outside [Q1 - 1.5 IQR, Q3 + 1.5 IQR], kept in samples). Leaves method, time_spent,
// target_reached, cpu_wall_median and error_curve at their defaults.
TimingStats summarize(std::vector<double> samples);

// relative_error of samples already sorted ascending (the cheap part of summarize()).
double relative_error_of_sorted(const std::vector<double>& sorted);

// ---- Mann-Whitney U ----

enum class TestMethod { automatic, exact, normal_approximation };

struct MannWhitneyResult {
    double u_first = 0;   // pairs (a_i > b_j) + 1/2 (a_i == b_j)
    double u_second = 0;  // n1 n2 - u_first
    double p_value = 1;   // two-sided
    double z = 0;         // normal approximation only: continuity-corrected |U - mean| / sd
    bool exact = false;   // counted the distribution of U
    bool ties = false;    // some values occur in both or the same sample more than once
};

// automatic: exact when n1, n2 <= mann_whitney_exact_limit and no ties, else the normal
// approximation with tie and continuity correction. Asking for `exact` with ties throws
// std::invalid_argument (the counted distribution assumes distinct values). Empty input: p = 1.
inline constexpr size_t mann_whitney_exact_limit = 20;
MannWhitneyResult mann_whitney_u(const std::vector<double>& first, const std::vector<double>& second,
                                 TestMethod method = TestMethod::automatic);

// The smallest two-sided p-value the U test can give for these sizes: 2 / C(n1 + n2, n1).
double mann_whitney_min_p_value(size_t n1, size_t n2);

// Hodges-Lehmann estimate of the shift second - first: median of all differences b_j - a_i.
double hodges_lehmann_shift(const std::vector<double>& first, const std::vector<double>& second);

// ---- Regression verdict ----

inline constexpr double cpu_implementation_threshold = 0.05;
inline constexpr double gpu_threshold = 0.02;

struct RegressionOptions {
    double alpha = 0.01;                               // significance of the two-sided U test
    double relative_threshold = gpu_threshold;         // |shift| / baseline median that matters
    size_t min_samples = min_samples_for_95_interval;  // per side
};

// The caller picks by device type (VK_PHYSICAL_DEVICE_TYPE_CPU: lavapipe, SwiftShader, ...).
RegressionOptions regression_options_for(bool cpu_implementation);

enum class ChangeVerdict { regression, improvement, unchanged, insufficient_data };
std::string_view to_string(ChangeVerdict);

struct TimingChange {
    ChangeVerdict verdict = ChangeVerdict::insufficient_data;
    double p_value = 1;
    bool exact_test = false;
    double shift_seconds = 0;    // Hodges-Lehmann, current - baseline
    double relative_change = 0;  // shift_seconds / baseline median
    double baseline_median = 0, current_median = 0;
    size_t baseline_samples = 0, current_samples = 0;
};

// regression: p < alpha and relative_change > threshold; improvement: p < alpha and
// relative_change < -threshold; insufficient_data: a side has fewer than min_samples samples, or
// the sizes cannot reach p < alpha at all, or the baseline median is not positive.
TimingChange compare_timings(const TimingStats& baseline, const TimingStats& current,
                             const RegressionOptions& options = {});

}  // namespace asb::measure
