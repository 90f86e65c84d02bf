// A against B on one machine, now: the ratio of two devices' (or drivers') times from
// interleaved rounds, A B A B ..., so that the machine's drift, which moves both alike within a
// round, cancels. No Vulkan, no JSON.
//
// Each round gives one log ratio, d = ln median(B's samples) - ln median(A's samples). The ratio is
// exp of the Hodges-Lehmann estimate of the d's (the median of their Walsh averages), with the
// distribution-free interval from Wilcoxon's signed-rank statistic: exact, given rounds whose log
// ratios are symmetric about their centre; no assumption of normality or of equal noise.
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

// Whether more rounds are wanted: fewer than min_rounds, or the interval still wider than the
// target and fewer than max_rounds.
bool wants_more_rounds(const RatioEstimate& estimate, const InterleavedOptions& options = {});

// P(W+ <= w) for Wilcoxon's signed-rank statistic of n untied values, w = 0 .. n(n+1)/2.
std::vector<double> signed_rank_cdf(uint32_t n);

}  // namespace asb::measure
