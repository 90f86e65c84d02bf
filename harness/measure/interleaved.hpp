// A against B on one machine, now: the ratio of two devices' (or drivers') times from
// interleaved rounds, A B B A A B ..., so that the machine's drift, which moves both alike within a
// round, cancels. No Vulkan, no JSON.
//
// Each round gives one log ratio, d = ln median(B's samples) - ln median(A's samples). Within one
// pair of processes the ratio is exp of the Hodges-Lehmann estimate of the d's (the median of their
// Walsh averages), with the distribution-free interval from Wilcoxon's signed-rank statistic:
// exact, given rounds whose log ratios are symmetric about their centre.
//
// But two processes of the same driver are not the same: each keeps, for its whole life, its own
// memory layout and placement, and on lavapipe here two processes' BLAS builds differed by up to
// 5% (sd 1.8% over 19 pairs) with intervals from their rounds as narrow as +-1%. So the rounds
// come in blocks, each block a fresh pair of processes, and with several blocks the interval is
// Student's t over the blocks' Hodges-Lehmann estimates: what varies between processes is in it.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace asb::measure {

struct InterleavedOptions {
    double confidence = 0.99;
    double relative_threshold = 0.01;  // |ratio - 1| that matters
    uint32_t min_rounds = 8;           // the fewest with a 99% interval (2 / 2^8 < 1%)
    uint32_t max_rounds = 200;
    double target_half_width = 0.01;   // stop once the interval's half width (in logs) is this
    // Blocks of rounds, each a fresh pair of processes (see above); with one block the rounds of
    // the one pair go on until the target, the time or max_rounds, with several each block takes
    // rounds_per_block rounds of each metric.
    uint32_t blocks = 6;
    uint32_t rounds_per_block = 8;
};

enum class RatioVerdict { slower, faster, same, unresolved, insufficient_data };
std::string_view to_string(RatioVerdict);

struct RatioEstimate {
    RatioVerdict verdict = RatioVerdict::insufficient_data;
    double ratio = 1;                // B / A
    double ci_low = 0, ci_high = 0;  // interval of the ratio
    double coverage = 0;             // its exact coverage (at least `confidence` when it exists)
    uint32_t rounds = 0;
};

// ln median(b) - ln median(a); 0 when either has no positive median.
double round_log_ratio(const std::vector<double>& a, const std::vector<double>& b);

// slower: the interval lies above 1 and the ratio exceeds 1 + threshold; faster: below 1 and under
// 1 - threshold; same: the interval lies within [1 - threshold, 1 + threshold]; unresolved
// otherwise; insufficient_data with fewer rounds than an interval at this confidence needs.
RatioEstimate estimate_ratio(const std::vector<double>& log_ratios, const InterleavedOptions& options = {});

// Rounds in blocks (one vector of log ratios per block, each a fresh pair of processes). With one
// block: estimate_ratio of its rounds. With several: the mean of the blocks' Hodges-Lehmann
// estimates and Student's t interval over them (insufficient_data under 2 blocks with rounds);
// `rounds` counts every round, coverage is the interval's nominal confidence.
RatioEstimate estimate_blocked_ratio(const std::vector<std::vector<double>>& blocks,
                                     const InterleavedOptions& options = {});

// The Hodges-Lehmann estimate of the centre of the values: the median of their Walsh averages.
double hodges_lehmann_centre(const std::vector<double>& values);

// Whether more rounds are wanted: fewer than min_rounds, or the interval still wider than the
// target and fewer than max_rounds.
bool wants_more_rounds(const RatioEstimate& estimate, const InterleavedOptions& options = {});

// P(W+ <= w) for Wilcoxon's signed-rank statistic of n untied values, w = 0 .. n(n+1)/2.
std::vector<double> signed_rank_cdf(uint32_t n);

}  // namespace asb::measure
