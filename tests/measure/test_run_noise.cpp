// The regression rules against a baseline of several runs (run_noise) and of A against B
// (interleaved), driven with simulated machines whose run-to-run noise is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "measure/interleaved.hpp"
#include "measure/run_noise.hpp"

namespace asb::measure {
namespace {

// A run's figure on a machine whose run effect has log standard deviation `between`, measured
// with a within-run standard error `within` (its 95% interval is median * exp(+-1.96 within)).
RunFigure simulated_run(std::mt19937_64& generator, double median, double between, double within) {
    std::normal_distribution<double> run_effect(0, between), sampling(0, within);
    const double log_median = std::log(median) + run_effect(generator) + sampling(generator);
    RunFigure figure;
    figure.median = std::exp(log_median);
    figure.ci_low = std::exp(log_median - 1.96 * within);
    figure.ci_high = std::exp(log_median + 1.96 * within);
    figure.samples = 30;
    return figure;
}

std::vector<RunFigure> simulated_baseline(std::mt19937_64& generator, size_t runs, double between) {
    std::vector<RunFigure> baseline;
    for (size_t i = 0; i < runs; ++i) baseline.push_back(simulated_run(generator, 1e-3, between, 0.01));
    return baseline;
}

TEST(RunNoise, UnchangedRerunsAreFlaggedAtMostAtHalfAlpha) {
    // The machine's runs scatter by 8%, less than the prior assumes (15%); the baseline holds 3 runs.
    std::mt19937_64 generator(1);
    RunNoiseOptions options = run_noise_options_for(true);
    const int trials = 20000;
    int regressions = 0, improvements = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const auto baseline = simulated_baseline(generator, 3, 0.08);
        const RunChange change = compare_with_runs(baseline, simulated_run(generator, 1e-3, 0.08, 0.01), options);
        regressions += change.verdict == ChangeVerdict::regression;
        improvements += change.verdict == ChangeVerdict::improvement;
    }
    // alpha / 2 = 0.5% of the trials, with room for the simulation's own scatter (3 sd). The bound
    // comes from the documented alpha (README: p < 0.01), not the options', so that a loosened
    // default fails here.
    const double documented_alpha = 0.01;
    ASSERT_EQ(options.alpha, documented_alpha);
    const double bound = trials * documented_alpha / 2 + 3 * std::sqrt(trials * documented_alpha / 2);
    EXPECT_LE(regressions, bound);
    EXPECT_LE(improvements, bound);
}

TEST(RunNoise, ATwofoldSlowdownIsFlaggedOnANoisyMachine) {
    // The same machine (runs scatter by 8%, as blas_build did here: 7.2% over 20 reruns), 2x and 3x
    // slower. With the CPU prior (15%) a doubling is flagged in nearly every trial, a tripling in all.
    std::mt19937_64 generator(2);
    const RunNoiseOptions options = run_noise_options_for(true);
    auto flagged_of = [&](double slowdown) {
        int flagged = 0;
        for (int trial = 0; trial < 1000; ++trial) {
            const auto baseline = simulated_baseline(generator, 3, 0.08);
            const RunChange change =
                compare_with_runs(baseline, simulated_run(generator, slowdown * 1e-3, 0.08, 0.01), options);
            flagged += change.verdict == ChangeVerdict::regression;
        }
        return flagged;
    };
    EXPECT_GE(flagged_of(2.0), 950);
    EXPECT_EQ(flagged_of(3.0), 1000);
}

TEST(RunNoise, TheModelByHand) {
    // Three runs at 1.0, 1.1 and 0.9 ms with no within-run error; prior 10% over 8 degrees of freedom.
    std::vector<RunFigure> baseline;
    for (double median : {1.0e-3, 1.1e-3, 0.9e-3}) baseline.push_back({median, median, median, 30});
    RunNoiseOptions options;
    options.prior = {0.10, 8};
    options.alpha = 0.01;
    options.relative_threshold = 0.05;
    const RunChange change = compare_with_runs(baseline, {1.5e-3, 1.5e-3, 1.5e-3, 30}, options);
    double mean = 0, squares = 0;
    for (double m : {1.0e-3, 1.1e-3, 0.9e-3}) mean += std::log(m) / 3;
    for (double m : {1.0e-3, 1.1e-3, 0.9e-3}) squares += std::pow(std::log(m) - mean, 2);
    const double tau_squared = (8 * 0.01 + squares) / 10;
    EXPECT_NEAR(change.sigma, std::sqrt(tau_squared * (1 + 1.0 / 3)), 1e-12);
    EXPECT_DOUBLE_EQ(change.degrees_of_freedom, 10);
    EXPECT_NEAR(change.baseline_median, std::exp(mean), 1e-15);
    EXPECT_NEAR(change.relative_change, 1.5e-3 / std::exp(mean) - 1, 1e-12);
    // t = d / sigma = 3.54 on 10 degrees of freedom, between the table's 3.169 (two-sided p 0.01) and
    // 3.581 (p 0.005).
    EXPECT_NEAR(std::log(1 + change.relative_change) / change.sigma, 3.54, 0.01);
    EXPECT_GT(change.p_value, 0.005);
    EXPECT_LT(change.p_value, 0.01);
    EXPECT_EQ(change.verdict, ChangeVerdict::regression);
    EXPECT_LT(change.ci_low, change.relative_change);
    EXPECT_GT(change.ci_high, change.relative_change);
}

TEST(RunNoise, MoreRunsAndPreciseRunsNarrowThePrediction) {
    // Runs at 0.95, 1.05 and 1.00 ms (about 5% apart), three of them or those repeated to ten, with a
    // prior of the same spread: ten runs leave less to guess.
    std::vector<RunFigure> three, ten;
    for (int i = 0; i < 10; ++i) {
        const double median = 1e-3 * (i % 3 == 0 ? 0.95 : i % 3 == 1 ? 1.05 : 1.0);
        if (i < 3) three.push_back({median, median * 0.99, median * 1.01, 30});
        ten.push_back({median, median * 0.99, median * 1.01, 30});
    }
    RunNoiseOptions options;
    options.prior = {0.05, 8};
    const RunFigure now{1e-3, 0.99e-3, 1.01e-3, 30};
    const RunChange with_three = compare_with_runs(three, now, options), with_ten = compare_with_runs(ten, now, options);
    EXPECT_LT(with_ten.ci_high - with_ten.ci_low, with_three.ci_high - with_three.ci_low);
    EXPECT_GT(with_ten.degrees_of_freedom, with_three.degrees_of_freedom);
    // A current run measured less precisely than the baseline's runs widens it.
    const RunFigure imprecise{1e-3, 0.8e-3, 1.25e-3, 6};
    EXPECT_GT(compare_with_runs(three, imprecise, options).sigma, compare_with_runs(three, now, options).sigma);
}

TEST(RunNoise, SmallOrUnjudgeableChanges) {
    std::vector<RunFigure> baseline;
    for (double median : {1.0e-3, 1.001e-3, 0.999e-3}) baseline.push_back({median, median, median, 30});
    RunNoiseOptions options;
    options.prior = {0.001, 8};  // a very quiet machine: 1.5% is significant, but below the 2% threshold
    options.relative_threshold = 0.02;
    EXPECT_EQ(compare_with_runs(baseline, {1.015e-3, 1.015e-3, 1.015e-3, 30}, options).verdict,
              ChangeVerdict::unchanged);
    EXPECT_EQ(compare_with_runs(baseline, {1.03e-3, 1.03e-3, 1.03e-3, 30}, options).verdict,
              ChangeVerdict::regression);
    EXPECT_EQ(compare_with_runs({}, {1e-3, 1e-3, 1e-3, 30}, options).verdict, ChangeVerdict::insufficient_data);
    EXPECT_EQ(compare_with_runs(baseline, {0, 0, 0, 0}, options).verdict, ChangeVerdict::insufficient_data);
    // One run: the prior alone says how far runs scatter.
    const RunChange single = compare_with_runs({baseline.front()}, {1e-3, 1e-3, 1e-3, 30}, options);
    EXPECT_DOUBLE_EQ(single.degrees_of_freedom, 8);
    EXPECT_NEAR(single.sigma, 0.001 * std::sqrt(2.0), 1e-12);
}

// ---- interleaved A/B ----

TEST(SignedRank, DistributionByHand) {
    const auto one = signed_rank_cdf(1);
    ASSERT_EQ(one.size(), 2u);
    EXPECT_DOUBLE_EQ(one[0], 0.5);
    EXPECT_DOUBLE_EQ(one[1], 1.0);
    // n = 3: subsets of {1, 2, 3} by sum: 0:1 1:1 2:1 3:2 4:1 5:1 6:1 of 8.
    const auto three = signed_rank_cdf(3);
    const double expected[] = {1, 2, 3, 5, 6, 7, 8};
    ASSERT_EQ(three.size(), 7u);
    for (size_t w = 0; w < 7; ++w) EXPECT_DOUBLE_EQ(three[w], expected[w] / 8) << w;
    EXPECT_NEAR(signed_rank_cdf(20).back(), 1.0, 1e-12);
}

TEST(Interleaved, EightRoundsAllSlowerAreSlower) {
    const std::vector<double> rounds = {0.05, 0.06, 0.04, 0.055, 0.045, 0.05, 0.052, 0.048};
    const RatioEstimate estimate = estimate_ratio(rounds);
    EXPECT_EQ(estimate.verdict, RatioVerdict::slower);
    EXPECT_NEAR(estimate.ratio, std::exp(0.05), 0.005);
    EXPECT_NEAR(estimate.ci_low, std::exp(0.04), 1e-12);  // with 8 rounds the 99% interval is [min, max]
    EXPECT_NEAR(estimate.ci_high, std::exp(0.06), 1e-12);
    EXPECT_NEAR(estimate.coverage, 1 - 2.0 / 256, 1e-12);
    EXPECT_EQ(estimate_ratio({0.05, 0.05, 0.05}).verdict, RatioVerdict::insufficient_data);
    EXPECT_TRUE(wants_more_rounds(estimate_ratio({0.05, 0.05, 0.05})));
}

TEST(Interleaved, IdenticalSidesContainOneAtTheStatedRate) {
    // A and B the same device: each round's log ratio is noise, symmetric about 0.
    std::mt19937_64 generator(3);
    std::normal_distribution<double> noise(0, 0.03);
    const int trials = 4000;
    int excluded = 0;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<double> rounds(20);
        for (double& r : rounds) r = noise(generator);
        const RatioEstimate estimate = estimate_ratio(rounds);
        excluded += estimate.ci_low > 1 || estimate.ci_high < 1;
    }
    EXPECT_LE(excluded, trials * 0.01 + 3 * std::sqrt(trials * 0.01));
}

TEST(Interleaved, ThreePercentSlowerIsFoundWhereTheRoundsAreQuiet) {
    std::mt19937_64 generator(4);
    std::normal_distribution<double> noise(std::log(1.03), 0.01);
    int slower = 0;
    for (int trial = 0; trial < 100; ++trial) {
        std::vector<double> rounds(20);
        for (double& r : rounds) r = noise(generator);
        slower += estimate_ratio(rounds).verdict == RatioVerdict::slower;
    }
    EXPECT_GE(slower, 99);
}

// Each pair of processes carries its own effect (sd 2%, as two lavapipe processes' BLAS builds do
// here), the rounds within it little noise (0.5%).
std::vector<std::vector<double>> simulated_blocks(std::mt19937_64& generator, double shift, size_t blocks,
                                                  size_t rounds) {
    std::normal_distribution<double> process(0, 0.02), round(0, 0.005);
    std::vector<std::vector<double>> out(blocks);
    for (auto& block : out) {
        const double effect = process(generator);
        for (size_t r = 0; r < rounds; ++r) block.push_back(shift + effect + round(generator));
    }
    return out;
}

TEST(Interleaved, BlocksOfFreshProcessesKeepTheStatedCoverage) {
    std::mt19937_64 generator(5);
    const int trials = 4000;
    int excluded_blocked = 0, excluded_one_pair = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const auto blocks = simulated_blocks(generator, 0.0, 6, 8);
        const RatioEstimate blocked = estimate_blocked_ratio(blocks);
        excluded_blocked += blocked.ci_low > 1 || blocked.ci_high < 1;
        // The same rounds as if from one pair of processes: its interval knows nothing of the
        // process effect, and excludes 1 far more often than 1%.
        const RatioEstimate one_pair = estimate_ratio(blocks.front());
        excluded_one_pair += one_pair.ci_low > 1 || one_pair.ci_high < 1;
    }
    EXPECT_LE(excluded_blocked, trials * 0.01 + 3 * std::sqrt(trials * 0.01));
    EXPECT_GT(excluded_one_pair, trials / 2);
    const auto blocks = simulated_blocks(generator, 0.0, 6, 8);
    const RatioEstimate e = estimate_blocked_ratio(blocks);
    EXPECT_EQ(e.rounds, 48u);
    EXPECT_DOUBLE_EQ(e.coverage, 0.99);
    EXPECT_EQ(estimate_blocked_ratio({{0.1, 0.1}}).verdict, estimate_ratio({0.1, 0.1}).verdict);
    EXPECT_EQ(estimate_blocked_ratio({{0.1}, {}}).verdict, RatioVerdict::insufficient_data);
}

TEST(Interleaved, BlocksFindATenPercentSlowdownThroughTheProcessEffect) {
    std::mt19937_64 generator(6);
    int slower = 0;
    for (int trial = 0; trial < 200; ++trial)
        slower += estimate_blocked_ratio(simulated_blocks(generator, std::log(1.10), 6, 8)).verdict == RatioVerdict::slower;
    EXPECT_GE(slower, 198);
    // By hand: blocks centred at 0.01, 0.03, 0.02: mean 0.02, sd 0.01, t(0.995, 2) = 9.925.
    const RatioEstimate e = estimate_blocked_ratio({{0.01, 0.01}, {0.03, 0.03}, {0.02, 0.02}});
    EXPECT_NEAR(e.ratio, std::exp(0.02), 1e-12);
    EXPECT_NEAR(e.ci_high, std::exp(0.02 + 9.925 * 0.01 / std::sqrt(3.0)), 1e-4);
}

TEST(Interleaved, MoreRoundsUntilTheTargetOrTheLimit) {
    InterleavedOptions options;
    options.target_half_width = 0.01;
    options.max_rounds = 30;
    options.blocks = 1;
    std::vector<double> wide = {0.1, -0.1, 0.12, -0.08, 0.09, -0.11, 0.1, -0.1};
    EXPECT_TRUE(wants_more_rounds(estimate_ratio(wide, options), options));
    std::vector<double> narrow(10, 0.001);
    narrow[3] = 0.002;
    EXPECT_FALSE(wants_more_rounds(estimate_ratio(narrow, options), options));
    std::vector<double> many(30);
    for (size_t i = 0; i < many.size(); ++i) many[i] = (i % 2 ? 0.1 : -0.1);
    EXPECT_FALSE(wants_more_rounds(estimate_ratio(many, options), options));
    EXPECT_EQ(estimate_ratio(many, options).verdict, RatioVerdict::unresolved);
    std::vector<double> same(12, 0.0);
    same[0] = 0.001;
    EXPECT_EQ(estimate_ratio(same, options).verdict, RatioVerdict::same);
}

// Hodges-Lehmann centre by hand: the median of the Walsh averages (x_i + x_j) / 2, i <= j, the
// values themselves included. {0, 1, 5}: averages 0, 0.5, 1, 2.5, 3, 5 -> median (1 + 2.5) / 2 = 1.75;
// without the values themselves (0.5, 2.5, 3) it would be 2.5.
TEST(Interleaved, HodgesLehmannCentreAndRoundRatioByHand) {
    EXPECT_DOUBLE_EQ(hodges_lehmann_centre({0, 1, 5}), 1.75);
    EXPECT_DOUBLE_EQ(hodges_lehmann_centre({2}), 2);
    // B / A: B's median over A's, in logs.
    EXPECT_NEAR(round_log_ratio({1, 1, 1}, {2, 2, 2}), std::log(2.0), 1e-15);
    EXPECT_EQ(round_log_ratio({}, {1}), 0);
}

// The verdict rules by hand, on rounds whose interval is known: 12 rounds whose log ratios are
// all d have the interval [exp(d), exp(d)].
TEST(Interleaved, VerdictRulesAtTheirBounds) {
    const InterleavedOptions options;  // threshold 1%
    auto verdict_of = [&](double ratio) {
        return estimate_ratio(std::vector<double>(12, std::log(ratio)), options).verdict;
    };
    EXPECT_EQ(verdict_of(1.05), RatioVerdict::slower);
    EXPECT_EQ(verdict_of(0.95), RatioVerdict::faster);
    EXPECT_EQ(verdict_of(1.005), RatioVerdict::same);  // within the threshold: the same
    EXPECT_EQ(verdict_of(1.015), RatioVerdict::slower);
    EXPECT_EQ(verdict_of(1.0199), RatioVerdict::slower);
    // 12 rounds with ratios evenly from `low` to `high`.
    auto rounds_from = [&](double low, double high) {
        std::vector<double> rounds;
        for (int i = 0; i < 12; ++i) rounds.push_back(std::log(low + (high - low) * i / 11.0));
        return estimate_ratio(rounds, options);
    };
    // An interval reaching below 1 is not "slower", however far the estimate: rounds 0.98 .. 1.06
    // give ratio 1.0198 in [0.9945, 1.0454] (Walsh averages 8 and 71 of 78; n = 12 has
    // P(W+ <= 7) <= 0.5%), its low end above 1 - threshold.
    const RatioEstimate e = rounds_from(0.98, 1.06);
    ASSERT_NEAR(e.ci_low, 0.99452, 1e-4);
    ASSERT_NEAR(e.ratio, 1.01976, 1e-4);
    EXPECT_EQ(e.verdict, RatioVerdict::unresolved);
    // Within [1 - 2 threshold, 1 + 2 threshold] but not [1 - threshold, 1 + threshold]: not "same".
    // Rounds 0.983 .. 1.017: [0.98918, 1.01081].
    const RatioEstimate n = rounds_from(0.983, 1.017);
    ASSERT_NEAR(n.ci_low, 0.98918, 1e-4);
    ASSERT_NEAR(n.ci_high, 1.01081, 1e-4);
    EXPECT_EQ(n.verdict, RatioVerdict::unresolved);
}

// The documented defaults (run_noise.hpp, interleaved.hpp, README): alpha 0.01; the priors tau0 15%
// (CPU) and 3% (GPU) over nu0 = 8; thresholds 5% / 2%; A/B at 99% with a 1% threshold, 8 rounds
// at least (2 / 2^8 < 1%).
TEST(RunNoise, DefaultsArePinnedToTheirDocumentedValues) {
    const RunNoiseOptions plain;
    EXPECT_EQ(plain.alpha, 0.01);
    EXPECT_EQ(plain.prior.relative_sd, gpu_run_noise.relative_sd);
    EXPECT_EQ(plain.prior.degrees_of_freedom, gpu_run_noise.degrees_of_freedom);
    EXPECT_EQ(cpu_run_noise.relative_sd, 0.15);
    EXPECT_EQ(cpu_run_noise.degrees_of_freedom, 8);
    EXPECT_EQ(gpu_run_noise.relative_sd, 0.03);
    EXPECT_EQ(gpu_run_noise.degrees_of_freedom, 8);
    const RunNoiseOptions cpu = run_noise_options_for(true), gpu = run_noise_options_for(false);
    EXPECT_EQ(cpu.prior.relative_sd, 0.15);
    EXPECT_EQ(cpu.relative_threshold, 0.05);
    EXPECT_EQ(gpu.prior.relative_sd, 0.03);
    EXPECT_EQ(gpu.relative_threshold, 0.02);
    EXPECT_EQ(cpu.alpha, 0.01);
    const InterleavedOptions ab;
    EXPECT_EQ(ab.confidence, 0.99);
    EXPECT_EQ(ab.relative_threshold, 0.01);
    EXPECT_EQ(ab.min_rounds, 8u);
    // 8 rounds is the fewest with a 99% signed-rank interval: P(W+ = 0) = 2^-n <= 0.5%.
    EXPECT_GT(signed_rank_cdf(7)[0], (1 - ab.confidence) / 2);
    EXPECT_LE(signed_rank_cdf(8)[0], (1 - ab.confidence) / 2);
    EXPECT_EQ(estimate_ratio(std::vector<double>(7, 0.1), ab).verdict, RatioVerdict::insufficient_data);
}

// The predictive standard deviation's within-run term and the interval by hand: a current run
// whose 95% interval is wider than the baseline runs' widens sigma by the excess.
TEST(RunNoise, WithinRunExcessAndIntervalByHand) {
    std::vector<RunFigure> baseline;
    for (double median : {1.0e-3, 1.1e-3, 0.9e-3}) baseline.push_back({median, median, median, 30});
    RunNoiseOptions options;
    options.prior = {0.10, 8};
    // Interval exp(+-1.96 * 0.05) around 1.2 ms: a log standard error of 0.05 (z = 1.959964).
    const double w = 0.05, z = 1.959963984540054;
    const RunFigure current{1.2e-3, 1.2e-3 * std::exp(-z * w), 1.2e-3 * std::exp(z * w), 30};
    EXPECT_NEAR(log_standard_error(current), w, 1e-9);
    const RunChange change = compare_with_runs(baseline, current, options);
    double mean = 0, squares = 0;
    for (double m : {1.0e-3, 1.1e-3, 0.9e-3}) mean += std::log(m) / 3;
    for (double m : {1.0e-3, 1.1e-3, 0.9e-3}) squares += std::pow(std::log(m) - mean, 2);
    const double tau_squared = (8 * 0.01 + squares) / 10;
    const double sigma = std::sqrt(tau_squared * (1 + 1.0 / 3) + w * w);
    EXPECT_NEAR(change.sigma, sigma, 1e-10);
    // t(0.995, 10) = 3.169273 (tables): the 99% interval of exp(d) - 1.
    const double d = std::log(1.2e-3) - mean;
    EXPECT_NEAR(change.ci_low, std::expm1(d - 3.169273 * sigma), 1e-5);
    EXPECT_NEAR(change.ci_high, std::expm1(d + 3.169273 * sigma), 1e-5);
    // Two-sided p of t = d / sigma = 0.185672 / 0.125911 = 1.47463 over 10 degrees of freedom:
    // 2 P(T > 1.47463) = 0.17109 (the t density integrated numerically).
    EXPECT_NEAR(d / sigma, 1.47463, 1e-5);
    EXPECT_NEAR(change.p_value, 0.17109, 1e-4);
    EXPECT_EQ(change.verdict, ChangeVerdict::unchanged);
}

}  // namespace
}  // namespace asb::measure
