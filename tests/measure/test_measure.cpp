#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "measure/repeat.hpp"
#include "measure/statistics.hpp"

namespace asb::measure {
namespace {

std::vector<double> lognormal_samples(std::mt19937_64& generator, size_t count, double median, double sigma) {
    std::lognormal_distribution<double> distribution(std::log(median), sigma);
    std::vector<double> samples(count);
    for (double& sample : samples) sample = distribution(generator);
    return samples;
}

std::vector<double> scaled(std::vector<double> samples, double factor) {
    for (double& sample : samples) sample *= factor;
    return samples;
}

TimingStats stats_of(std::vector<double> samples) {
    return summarize(std::move(samples));
}

// ---- summarize on hand-computable samples ----

TEST(Summarize, MedianMadAndIntervalOfOneToTen) {
    // Sorted 1..10: median (5 + 6) / 2; |x - 5.5| = 4.5 3.5 2.5 1.5 .5 .5 1.5 2.5 3.5 4.5 -> MAD 2.5.
    // Bin(10, 1/2): P(B <= 1) = 11/1024 <= 0.025 < P(B <= 2) = 56/1024, so ranks 2 and 9.
    TimingStats stats = summarize({7, 3, 10, 1, 5, 9, 2, 8, 6, 4});
    EXPECT_DOUBLE_EQ(stats.median, 5.5);
    EXPECT_DOUBLE_EQ(stats.mad, 2.5);
    EXPECT_DOUBLE_EQ(stats.ci_low, 2);
    EXPECT_DOUBLE_EQ(stats.ci_high, 9);
    EXPECT_DOUBLE_EQ(stats.ci_coverage, 1 - 22.0 / 1024);
    EXPECT_DOUBLE_EQ(stats.relative_error, 3.5 / 5.5);
    EXPECT_TRUE(stats.outliers.empty());
    EXPECT_EQ(stats.samples, (std::vector<double>{7, 3, 10, 1, 5, 9, 2, 8, 6, 4}));  // order kept
}

TEST(Summarize, SixSamplesIsTheSmallestNinetyFivePercentInterval) {
    // n = 6: [x(1), x(6)] covers with 1 - 2/64; n = 5: 1 - 2/32 = 0.9375 < 0.95.
    TimingStats six = summarize({3, 1, 2, 6, 5, 4});
    EXPECT_DOUBLE_EQ(six.ci_low, 1);
    EXPECT_DOUBLE_EQ(six.ci_high, 6);
    EXPECT_DOUBLE_EQ(six.ci_coverage, 62.0 / 64);
    EXPECT_DOUBLE_EQ(six.relative_error, 2.5 / 3.5);

    TimingStats five = summarize({3, 1, 2, 5, 4});
    EXPECT_DOUBLE_EQ(five.median, 3);
    EXPECT_DOUBLE_EQ(five.ci_low, 1);
    EXPECT_DOUBLE_EQ(five.ci_high, 5);
    EXPECT_DOUBLE_EQ(five.ci_coverage, 1 - 2.0 / 32);
    EXPECT_TRUE(std::isinf(five.relative_error));

    TimingStats none = summarize({});
    EXPECT_TRUE(std::isinf(none.relative_error));
    EXPECT_EQ(none.median, 0);
}

TEST(Summarize, TukeyFencesFlagButKeepOutliers) {
    // Sorted 1 10 11 12 13 14 100: Q1 = 10.5, Q3 = 13.5 (type 7), IQR 3, fences 6 and 18.
    TimingStats stats = summarize({10, 100, 11, 12, 1, 13, 14});
    EXPECT_EQ(stats.outliers, (std::vector<uint32_t>{1, 4}));
    EXPECT_EQ(stats.samples.size(), 7u);
    EXPECT_DOUBLE_EQ(stats.median, 12);
}

TEST(MedianInterval, MatchesPublishedTableAndApproximation) {
    MedianInterval hundred = median_interval_ranks(100);  // the classic table: x(40), x(61)
    ASSERT_TRUE(hundred.exists);
    EXPECT_EQ(hundred.lower_rank, 40u);
    EXPECT_EQ(hundred.upper_rank, 61u);
    EXPECT_GE(hundred.coverage, 0.95);
    EXPECT_FALSE(median_interval_ranks(5).exists);
    EXPECT_TRUE(median_interval_ranks(6).exists);
    for (size_t n : {200u, 1000u, 5000u}) {
        MedianInterval exact = median_interval_ranks(n, confidence_95, IntervalMethod::exact_binomial);
        MedianInterval approximate =
            median_interval_ranks(n, confidence_95, IntervalMethod::normal_approximation);
        EXPECT_LE(std::abs(static_cast<long>(exact.lower_rank) - static_cast<long>(approximate.lower_rank)),
                  1)
            << n;
        EXPECT_NEAR(exact.coverage, approximate.coverage, 0.01) << n;
        EXPECT_GE(exact.coverage, 0.95) << n;
    }
    EXPECT_NEAR(binomial_cdf(1, 10, 0.5), 11.0 / 1024, 1e-15);
    EXPECT_NEAR(binomial_cdf(2, 20, 0.1), 0.6769268, 1e-7);  // 0.9^20 + 20 .1 .9^19 + 190 .01 .9^18
}

// The normal approximation's rank by hand: k = floor(n/2 + 1/2 - z sqrt(n)/2), z = 1.959964 (the
// 97.5% normal quantile), and the interval [x_(k), x_(n-k+1)].
//   n = 1001: floor(501 - 1.959964 * 15.8193) = floor(469.995) = 469
//   n = 5000: floor(2500.5 - 1.959964 * 35.3553) = floor(2431.205) = 2431
//   n = 200:  floor(100.5 - 1.959964 * 7.07107) = floor(86.641) = 86
TEST(MedianInterval, NormalApproximationRanksByHand) {
    const auto normal = [](size_t n) {
        return median_interval_ranks(n, confidence_95, IntervalMethod::normal_approximation);
    };
    EXPECT_EQ(normal(1001).lower_rank, 469u);
    EXPECT_EQ(normal(1001).upper_rank, 533u);
    EXPECT_EQ(normal(5000).lower_rank, 2431u);
    EXPECT_EQ(normal(5000).upper_rank, 2570u);
    EXPECT_EQ(normal(200).lower_rank, 86u);
    EXPECT_EQ(normal(200).upper_rank, 115u);
    // Coverage of [x_(2431), x_(2570)]: 1 - 2 P(Z > (2500 - 2430.5) / 35.3553) = 1 - 2 P(Z > 1.96576).
    EXPECT_NEAR(normal(5000).coverage, 0.950674, 1e-5);
    // The documented switch (statistics.hpp): exact up to exact_binomial_limit = 1000, normal above.
    EXPECT_EQ(exact_binomial_limit, 1000u);
    for (size_t n = 6; n <= 1000; ++n) {
        const auto automatic = median_interval_ranks(n);
        const auto exact = median_interval_ranks(n, confidence_95, IntervalMethod::exact_binomial);
        ASSERT_EQ(automatic.lower_rank, exact.lower_rank) << n;
        ASSERT_EQ(automatic.coverage, exact.coverage) << n;
    }
    for (size_t n : {1001u, 1500u}) EXPECT_EQ(median_interval_ranks(n).coverage, normal(n).coverage) << n;
}

// The exact ranks by hand: the largest k with P(B <= k - 1) <= 2.5%, B ~ Bin(n, 1/2).
//   n = 6:  P(B <= 0) = 1/64 = 1.6%: k = 1, coverage 1 - 2/64 = 0.96875
//   n = 9:  P(B <= 1) = 10/512 = 2.0%: k = 2, coverage 1 - 20/512 = 0.9609375
//   n = 20: P(B <= 5) = 21700/2^20 = 2.07%, P(B <= 6) = 5.8%: k = 6, coverage 1 - 43400/2^20
TEST(MedianInterval, ExactRanksByHand) {
    EXPECT_EQ(median_interval_ranks(6).lower_rank, 1u);
    EXPECT_EQ(median_interval_ranks(6).upper_rank, 6u);
    EXPECT_NEAR(median_interval_ranks(6).coverage, 0.96875, 1e-12);
    EXPECT_EQ(median_interval_ranks(9).lower_rank, 2u);
    EXPECT_EQ(median_interval_ranks(9).upper_rank, 8u);
    EXPECT_NEAR(median_interval_ranks(9).coverage, 0.9609375, 1e-12);
    EXPECT_EQ(median_interval_ranks(20).lower_rank, 6u);
    EXPECT_EQ(median_interval_ranks(20).upper_rank, 15u);
    EXPECT_NEAR(median_interval_ranks(20).coverage, 1 - 43400.0 / 1048576, 1e-12);
    // The documented confidence and the fewest samples for it.
    EXPECT_EQ(confidence_95, 0.95);
    EXPECT_EQ(min_samples_for_95_interval, 6u);
    EXPECT_EQ(RegressionOptions{}.min_samples, 6u);
}

// The documented regression defaults (README, "Using it" and statistics.hpp): p < 0.01, a shift
// beyond 5% on CPU devices and 2% on GPUs.
TEST(CompareTimings, DefaultsArePinnedToTheirDocumentedValues) {
    EXPECT_EQ(RegressionOptions{}.alpha, 0.01);
    EXPECT_EQ(regression_options_for(true).relative_threshold, 0.05);
    EXPECT_EQ(regression_options_for(false).relative_threshold, 0.02);
    EXPECT_EQ(regression_options_for(true).alpha, 0.01);
}

// The true median exp(mu) of a lognormal lies inside the interval in (coverage) of the trials;
// the count must fall inside the central 99.9% of Bin(trials, coverage).
TEST(Summarize, IntervalCoversTheTrueMedianAtTheStatedRate) {
    const uint64_t trials = 2000;
    const double true_median = 1e-3;
    std::mt19937_64 generator(20240611);
    for (size_t n : {6u, 10u, 25u, 60u}) {
        uint64_t covered = 0;
        double coverage = 0;
        for (uint64_t trial = 0; trial < trials; ++trial) {
            TimingStats stats = summarize(lognormal_samples(generator, n, true_median, 0.5));
            coverage = stats.ci_coverage;
            if (stats.ci_low <= true_median && true_median <= stats.ci_high) ++covered;
        }
        ASSERT_GE(coverage, 0.95);
        EXPECT_GE(covered, binomial_quantile(0.0005, trials, coverage)) << "n = " << n;
        EXPECT_LE(covered, binomial_quantile(0.9995, trials, coverage)) << "n = " << n;
    }
}

// ---- Mann-Whitney U ----

TEST(MannWhitney, ExactPValuesOfHandCheckedExamples) {
    // Complete separation, 3 + 3: one ordering of C(6, 3) = 20 has U = 0, p = 2 / 20.
    MannWhitneyResult separated = mann_whitney_u({1, 2, 3}, {4, 5, 6});
    EXPECT_TRUE(separated.exact);
    EXPECT_DOUBLE_EQ(separated.u_first, 0);
    EXPECT_DOUBLE_EQ(separated.p_value, 0.1);
    // Interleaved: U = 3 (3>2, 5>2, 5>4); counts of U = 0..3 for 3 + 3 are 1 1 2 3: p = 2 * 7/20.
    MannWhitneyResult interleaved = mann_whitney_u({1, 3, 5}, {2, 4, 6});
    EXPECT_DOUBLE_EQ(interleaved.u_first, 3);
    EXPECT_DOUBLE_EQ(interleaved.p_value, 0.7);
    // 4 + 4 separated: 2 / C(8, 4) = 2/70, the same whichever sample comes first.
    EXPECT_DOUBLE_EQ(mann_whitney_u({1, 2, 3, 4}, {5, 6, 7, 8}).p_value, 2.0 / 70);
    EXPECT_DOUBLE_EQ(mann_whitney_u({5, 6, 7, 8}, {1, 2, 3, 4}).p_value, 2.0 / 70);
    EXPECT_NEAR(mann_whitney_u({5, 6, 7, 8}, {1, 2, 3, 4}).p_value, mann_whitney_min_p_value(4, 4), 1e-15);
    // 20 + 20 separated: the extreme tail of the counted distribution.
    std::vector<double> low, high;
    for (int i = 0; i < 20; ++i) low.push_back(i), high.push_back(100 + i);
    MannWhitneyResult extreme = mann_whitney_u(low, high);
    EXPECT_TRUE(extreme.exact);
    EXPECT_NEAR(extreme.p_value / mann_whitney_min_p_value(20, 20), 1, 1e-9);
}

TEST(MannWhitney, NormalApproximationWithTiesByHand) {
    // a = 1 2 2 3 4, b = 3 3 5 6 7 8: midranks give R1 = 18, U1 = 18 - 15 = 3; ties: 2 (x2), 3 (x3),
    // sum t^3 - t = 6 + 24 = 30; var = 30/12 (12 - 30/110) = 29.3182; z = (12 - 0.5) / 5.41463 =
    // 2.123877; p = erfc(z / sqrt 2) = 0.0336804.
    MannWhitneyResult result = mann_whitney_u({1, 2, 2, 3, 4}, {3, 3, 5, 6, 7, 8});
    EXPECT_FALSE(result.exact);
    EXPECT_TRUE(result.ties);
    EXPECT_DOUBLE_EQ(result.u_first, 3);
    EXPECT_NEAR(result.z, 2.12387681214761, 1e-10);
    EXPECT_NEAR(result.p_value, 0.03368044581929329, 1e-12);
    EXPECT_THROW(mann_whitney_u({1, 2, 2}, {3, 4, 5}, TestMethod::exact), std::invalid_argument);
    EXPECT_DOUBLE_EQ(mann_whitney_u({2, 2, 2}, {2, 2, 2}).p_value, 1);
}

TEST(MannWhitney, ExactAndApproximateBranchesAgree) {
    std::mt19937_64 generator(7);
    std::normal_distribution<double> noise(0, 1);
    for (int trial = 0; trial < 40; ++trial) {
        std::vector<double> first(20), second(18);
        for (double& x : first) x = noise(generator);
        for (double& x : second) x = noise(generator) + 0.05 * trial;  // from no shift to a large one
        MannWhitneyResult exact = mann_whitney_u(first, second, TestMethod::exact);
        MannWhitneyResult approximate = mann_whitney_u(first, second, TestMethod::normal_approximation);
        ASSERT_TRUE(exact.exact);
        ASSERT_FALSE(approximate.exact);
        EXPECT_DOUBLE_EQ(exact.u_first, approximate.u_first);
        EXPECT_NEAR(exact.p_value, approximate.p_value, 0.01) << "trial " << trial;
        EXPECT_TRUE(mann_whitney_u(first, second).exact);  // automatic picks exact at 20 + 18
    }
}

TEST(HodgesLehmann, MedianOfPairwiseDifferences) {
    // b - a over {1,2,3} x {2,3,4,10}: -1 0 0 1 1 1 2 2 3 7 8 9 -> (1 + 2) / 2.
    EXPECT_DOUBLE_EQ(hodges_lehmann_shift({1, 2, 3}, {2, 3, 4, 10}), 1.5);
}

// ---- regression verdicts: slowdown injection ----

TEST(CompareTimings, InjectedSlowdownsAreRegressions) {
    std::mt19937_64 generator(99);
    TimingStats baseline = stats_of(lognormal_samples(generator, 30, 1e-3, 0.05));
    std::vector<double> unchanged = lognormal_samples(generator, 30, 1e-3, 0.05);
    const RegressionOptions gpu = regression_options_for(false);

    TimingChange twice = compare_timings(baseline, stats_of(scaled(unchanged, 2.0)), gpu);
    EXPECT_EQ(twice.verdict, ChangeVerdict::regression);
    EXPECT_LT(twice.p_value, 1e-6);
    EXPECT_NEAR(twice.relative_change, 1.0, 0.1);

    TimingChange ten_percent = compare_timings(baseline, stats_of(scaled(unchanged, 1.1)), gpu);
    EXPECT_EQ(ten_percent.verdict, ChangeVerdict::regression);
    EXPECT_NEAR(ten_percent.relative_change, 0.1, 0.04);

    TimingChange cpu_ten_percent =
        compare_timings(baseline, stats_of(scaled(unchanged, 1.1)), regression_options_for(true));
    EXPECT_EQ(cpu_ten_percent.verdict, ChangeVerdict::regression);

    EXPECT_EQ(compare_timings(baseline, stats_of(scaled(unchanged, 0.5)), gpu).verdict,
              ChangeVerdict::improvement);
}

TEST(CompareTimings, SignificantButSmallChangesStayUnchanged) {
    // 1% slower with very little noise: p is tiny, but 1% is below both thresholds.
    std::mt19937_64 generator(5);
    TimingStats baseline = stats_of(lognormal_samples(generator, 200, 1e-3, 0.002));
    TimingStats current = stats_of(scaled(lognormal_samples(generator, 200, 1e-3, 0.002), 1.01));
    TimingChange change = compare_timings(baseline, current, regression_options_for(false));
    EXPECT_LT(change.p_value, 1e-10);
    EXPECT_EQ(change.verdict, ChangeVerdict::unchanged);
    RegressionOptions strict;
    strict.relative_threshold = 0.005;
    EXPECT_EQ(compare_timings(baseline, current, strict).verdict, ChangeVerdict::regression);
}

TEST(CompareTimings, TooFewSamplesAreInsufficientData) {
    TimingStats five = summarize({1, 1.1, 1.2, 1.3, 1.4});
    TimingStats slow = summarize({5, 5.1, 5.2, 5.3, 5.4, 5.5});
    EXPECT_EQ(compare_timings(five, slow).verdict, ChangeVerdict::insufficient_data);
    // 4 + 4 cannot reach p < 0.01 (the smallest p is 2/70) even when asked to try.
    RegressionOptions permissive;
    permissive.min_samples = 1;
    EXPECT_EQ(
        compare_timings(summarize({1, 1.1, 1.2, 1.3}), summarize({5, 5.1, 5.2, 5.3}), permissive).verdict,
        ChangeVerdict::insufficient_data);
    EXPECT_EQ(
        compare_timings(summarize({1, 1.1, 1.2, 1.3, 1.4}), summarize({5, 5.1, 5.2, 5.3, 5.4}), permissive)
            .verdict,
        ChangeVerdict::regression);
}

// Unchanged distribution, many seeded reruns: the U test alone (threshold 0) may reject in about
// alpha of them; allow up to the 99.9% quantile of Bin(trials, alpha). The threshold only removes.
TEST(CompareTimings, FalsePositiveRateOfUnchangedRunsIsBoundedByAlpha) {
    const uint64_t trials = 1000;
    std::mt19937_64 generator(123456);
    for (size_t n : {15u, 40u}) {  // exact branch and normal branch
        RegressionOptions test_only;
        test_only.relative_threshold = 0;
        uint64_t rejected = 0, flagged = 0;
        for (uint64_t trial = 0; trial < trials; ++trial) {
            TimingStats baseline = stats_of(lognormal_samples(generator, n, 1e-3, 0.3));
            TimingStats current = stats_of(lognormal_samples(generator, n, 1e-3, 0.3));
            if (compare_timings(baseline, current, test_only).verdict != ChangeVerdict::unchanged) ++rejected;
            if (compare_timings(baseline, current, regression_options_for(false)).verdict !=
                ChangeVerdict::unchanged)
                ++flagged;
        }
        // The documented alpha (README: p < 0.01), not the options': a loosened default fails.
        EXPECT_LE(rejected, binomial_quantile(0.999, trials, 0.01)) << "n = " << n;
        EXPECT_LE(flagged, rejected) << "n = " << n;
    }
}

// ---- repetition with a synthetic device ----

// A device whose repetitions take `median` seconds (lognormal scatter), slower by `ramp` while it
// warms up: the k-th repetition overall takes (1 + ramp * decay^k) times as long. Each submission
// costs its device time plus a fixed CPU overhead.
struct SyntheticDevice {
    std::mt19937_64 generator;
    std::lognormal_distribution<double> distribution;
    double ramp = 0;
    double decay = 0.5;
    double overhead_seconds = 1e-5;
    double total_cost = 0;
    uint32_t repetitions = 0, submissions = 0;
    std::vector<uint32_t> sizes;  // repetitions of each submission
    double first = 0;             // the first repetition's seconds
    Submission operator()(uint32_t count) {
        Submission s;
        for (uint32_t i = 0; i < count; ++i) {
            const double warming = 1 + ramp * std::pow(decay, static_cast<double>(repetitions++));
            s.device_seconds.push_back(distribution(generator) * warming);
        }
        if (repetitions == count) first = s.device_seconds.front();
        double device = 0;
        for (double t : s.device_seconds) device += t;
        s.cpu_wall_seconds = device + overhead_seconds;
        total_cost += s.cpu_wall_seconds;
        ++submissions;
        sizes.push_back(count);
        return s;
    }
};

SyntheticDevice device_of(uint64_t seed, double median, double sigma) {
    SyntheticDevice device;
    device.generator = std::mt19937_64(seed);
    device.distribution = std::lognormal_distribution<double>(std::log(median), sigma);
    return device;
}

TEST(MeasureSteady, LowNoiseStopsAtTheTarget) {
    SyntheticDevice device = device_of(1, 1e-3, 0.04);
    RepeatOptions options;
    TimingStats stats = measure_steady(std::ref(device), options);
    EXPECT_EQ(stats.method.kind, "steady");
    EXPECT_TRUE(stats.target_reached);
    EXPECT_LE(stats.relative_error, options.target_relative_error);
    EXPECT_GE(stats.samples.size(), options.min_repetitions);
    EXPECT_LT(stats.time_spent, options.time_budget_seconds);
    EXPECT_DOUBLE_EQ(stats.time_spent, device.total_cost);
    // 1 ms repetitions in submissions of about 25 ms, sized from the probe (one repetition).
    const auto expected_size = static_cast<uint32_t>(std::ceil(0.025 / device.first));
    EXPECT_GE(expected_size, 24u);
    EXPECT_LE(expected_size, 27u);
    EXPECT_EQ(stats.method.repetitions_per_submission, expected_size);
    ASSERT_GE(device.sizes.size(), 2u);
    EXPECT_EQ(device.sizes.front(), 1u);
    for (size_t i = 1; i < device.sizes.size(); ++i) EXPECT_EQ(device.sizes[i], expected_size);
    EXPECT_EQ(device.repetitions, stats.samples.size() + stats.method.warmup_repetitions);
    EXPECT_EQ(device.submissions, stats.method.submissions + stats.method.warmup_submissions);
    // The CPU time per repetition: the submission's, shared by its repetitions.
    EXPECT_NEAR(stats.cpu_wall_median, stats.median + 1e-5 / expected_size, 2e-5);
    // One curve point per measured submission; only the last reaches the target.
    ASSERT_EQ(stats.error_curve.size(), stats.method.submissions);
    for (size_t i = 0; i + 1 < stats.error_curve.size(); ++i) EXPECT_GT(stats.error_curve[i].relative_error, 0.02);
    EXPECT_DOUBLE_EQ(stats.error_curve.back().relative_error, stats.relative_error);
    EXPECT_DOUBLE_EQ(stats.error_curve.back().time_spent, stats.time_spent);
}

TEST(MeasureSteady, HighNoiseStopsAtTheBudget) {
    SyntheticDevice device = device_of(2, 1e-3, 1.5);
    RepeatOptions options;
    options.time_budget_seconds = 0.2;
    options.max_repetitions = 100000;
    TimingStats stats = measure_steady(std::ref(device), options);
    EXPECT_FALSE(stats.target_reached);
    EXPECT_GT(stats.relative_error, options.target_relative_error);
    EXPECT_GE(stats.time_spent, options.time_budget_seconds);
    EXPECT_DOUBLE_EQ(stats.time_spent, device.total_cost);
    EXPECT_GT(stats.samples.size(), options.min_repetitions);
    for (const ErrorCurvePoint& point : stats.error_curve) EXPECT_GT(point.relative_error, 0.02);
}

TEST(MeasureSteady, WarmUpRunsUntilTheDeviceStopsGettingFaster) {
    // Twice as slow at first, the excess halving every 4 repetitions: the first submissions of 25
    // repetitions still get faster, then the medians settle; what is measured is the warm device.
    SyntheticDevice device = device_of(3, 1e-3, 0.01);
    device.ramp = 1.0;
    device.decay = std::pow(0.5, 0.25);
    TimingStats stats = measure_steady(std::ref(device), {});
    EXPECT_TRUE(stats.method.settled);
    EXPECT_GE(stats.method.warmup_submissions, 3u);
    EXPECT_NEAR(stats.median, 1e-3, 0.01e-3);
    for (double sample : stats.samples) EXPECT_LT(sample, 1.06e-3);

    // Without the warm-up the same device is measured slow: the warm-up is what makes the difference.
    SyntheticDevice cold = device_of(3, 1e-3, 0.01);
    cold.ramp = 1.0;
    cold.decay = device.decay;
    RepeatOptions no_warmup;
    no_warmup.max_warmup_submissions = 1;
    no_warmup.max_repetitions_per_submission = 1;
    no_warmup.max_repetitions = 6;
    EXPECT_GT(measure_steady(std::ref(cold), no_warmup).median, 1.2e-3);
}

TEST(MeasureSteady, WarmUpStopsAtItsLimits) {
    // A device that keeps getting faster never settles: the warm-up ends at its submission limit,
    // and says so.
    SyntheticDevice device = device_of(4, 1e-3, 0.0);
    device.ramp = 100.0;
    device.decay = 0.95;  // 101 ms, one repetition a submission, each about 5% faster
    RepeatOptions options;
    options.max_warmup_submissions = 5;
    TimingStats stats = measure_steady(std::ref(device), options);
    EXPECT_FALSE(stats.method.settled);
    EXPECT_EQ(stats.method.warmup_submissions, 5u);
    // And at its share of the budget.
    // 20 ms at first, 2 a submission, the excess 10% smaller each repetition: still getting faster
    // by more than 2% a submission when a quarter of a 1 s budget is spent.
    SyntheticDevice slow = device_of(5, 0.01, 0.0);
    slow.ramp = 1.0;
    slow.decay = 0.9;
    RepeatOptions budget;
    budget.time_budget_seconds = 1.0;
    budget.max_warmup_fraction = 0.25;
    TimingStats limited = measure_steady(std::ref(slow), budget);
    EXPECT_EQ(limited.method.repetitions_per_submission, 2u);
    EXPECT_FALSE(limited.method.settled);
    EXPECT_GE(limited.method.warmup_seconds, 0.25);
    EXPECT_LT(limited.method.warmup_seconds, 0.25 + 0.04);
}

// A device that runs at a low clock, flat, until it has been busy for `ramp_after` seconds, then
// at a high one (a GPU raising its clocks after hundreds of milliseconds of load): its first
// submissions settle, but on the slow figure.
struct ClockedDevice {
    double slow = 3e-3, fast = 1e-3, ramp_after = 0.3, busy = 0;
    Submission operator()(uint32_t count) {
        Submission s;
        for (uint32_t i = 0; i < count; ++i) {
            const double t = busy < ramp_after ? slow : fast;
            s.device_seconds.push_back(t);
            busy += t;
        }
        s.cpu_wall_seconds = 0;
        for (double t : s.device_seconds) s.cpu_wall_seconds += t;
        return s;
    }
};

TEST(MeasureSteady, MinimumWarmUpOutlastsAFlatSlowStart) {
    ClockedDevice settles_slow;
    const TimingStats fooled = measure_steady(std::ref(settles_slow), {});
    EXPECT_TRUE(fooled.method.settled);
    EXPECT_DOUBLE_EQ(fooled.median, 3e-3);  // settled on the low clock: what the minimum is for

    ClockedDevice device;
    RepeatOptions options;
    options.min_warmup_seconds = 0.5;
    options.max_warmup_submissions = 2;  // the minimum outlasts the count and the budget's share
    options.time_budget_seconds = 0.4;
    const TimingStats stats = measure_steady(std::ref(device), options);
    EXPECT_GE(stats.method.warmup_seconds, 0.5);
    EXPECT_TRUE(stats.method.settled);
    EXPECT_DOUBLE_EQ(stats.median, 1e-3);
    // One median per warm-up submission after the probe: flat at 3 ms, then 1 ms.
    ASSERT_EQ(stats.method.warmup_medians.size(), stats.method.warmup_submissions - 1);
    EXPECT_DOUBLE_EQ(stats.method.warmup_medians.front(), 3e-3);
    EXPECT_DOUBLE_EQ(stats.method.warmup_medians.back(), 1e-3);

    // A device kept busy just before (the previous metric's work: the streak the device reports)
    // needs no more than the settle test: the minimum counts that work too.
    ClockedDevice warm;
    warm.busy = 1.0;  // past its ramp: fast from the first repetition
    auto reporting = [&warm](uint32_t count) {
        Submission s = warm(count);
        s.busy_streak_seconds = warm.busy;
        return s;
    };
    const TimingStats after_work = measure_steady(reporting, options);
    EXPECT_EQ(after_work.method.warmup_submissions, 2u);  // the probe and one settled submission
    EXPECT_LT(after_work.method.warmup_seconds, 0.05);
    EXPECT_DOUBLE_EQ(after_work.median, 1e-3);
    EXPECT_DOUBLE_EQ(default_min_warmup_seconds(true), 0.0);
    EXPECT_DOUBLE_EQ(default_min_warmup_seconds(false), kGpuMinWarmupSeconds);
}

TEST(MeasureSteady, RepetitionsPerSubmissionFollowTheFirstRepetition) {
    for (auto [seconds, expected] : {std::pair{0.1, 1u}, {0.01, 3u}, {1e-6, 64u}}) {
        SyntheticDevice device = device_of(6, seconds, 0.0);
        RepeatOptions options;
        options.max_repetitions = 12;
        TimingStats stats = measure_steady(std::ref(device), options);
        EXPECT_EQ(stats.method.repetitions_per_submission, expected) << seconds;
        // The last submission holds only what is left of max_repetitions.
        EXPECT_LE(stats.samples.size(), 12u);
    }
}

TEST(MeasureSteady, MinimumIsAlwaysTakenAndSubmissionsMustMatch) {
    SyntheticDevice device = device_of(7, 0.1, 0.5);
    RepeatOptions no_budget;
    no_budget.time_budget_seconds = 0;
    TimingStats minimum = measure_steady(std::ref(device), no_budget);
    EXPECT_EQ(minimum.samples.size(), no_budget.min_repetitions);
    EXPECT_EQ(minimum.error_curve.size(), 1u);
    auto short_submission = [](uint32_t count) {
        Submission s;
        s.device_seconds.assign(count > 1 ? count - 1 : 1, 1e-3);
        return s;
    };
    EXPECT_THROW(measure_steady(short_submission, {}), std::logic_error);
}

TEST(MeasureIsolated, IdlesBeforeEveryRepetitionAlone) {
    SyntheticDevice device = device_of(8, 1e-3, 0.05);
    std::vector<double> idles;
    RepeatOptions options;
    TimingStats stats = measure_isolated(std::ref(device), 0.2, [&](double s) { idles.push_back(s); }, options);
    EXPECT_EQ(stats.method.kind, "isolated");
    EXPECT_EQ(stats.method.warmup_submissions, 0u);
    EXPECT_DOUBLE_EQ(stats.method.idle_seconds, 0.2);
    EXPECT_EQ(idles.size(), stats.samples.size());
    for (uint32_t size : device.sizes) EXPECT_EQ(size, 1u);
    // The idle time counts against the budget: 2 s at 0.2 s each stops after about 10.
    EXPECT_GE(stats.samples.size(), options.min_repetitions);
    EXPECT_LE(stats.samples.size(), 10u);
    EXPECT_NEAR(stats.time_spent, device.total_cost + 0.2 * static_cast<double>(idles.size()), 1e-12);
}

TEST(SingleMeasurement, IsOneSampleWithItsKind) {
    TimingStats stats = single_measurement(2e-3, 3e-3);
    EXPECT_EQ(stats.method.kind, "single");
    ASSERT_EQ(stats.samples.size(), 1u);
    EXPECT_DOUBLE_EQ(stats.median, 2e-3);
    EXPECT_DOUBLE_EQ(stats.cpu_wall_median, 3e-3);
    EXPECT_TRUE(std::isinf(stats.relative_error));
}

}  // namespace
}  // namespace asb::measure
