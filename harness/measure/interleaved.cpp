#include "measure/interleaved.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

#include "measure/statistics.hpp"

namespace asb::measure {

std::string_view to_string(RatioVerdict verdict) {
    switch (verdict) {
        case RatioVerdict::slower:
            return "slower";
        case RatioVerdict::faster:
            return "faster";
        case RatioVerdict::same:
            return "same";
        case RatioVerdict::unresolved:
            return "unresolved";
        case RatioVerdict::insufficient_data:
            return "insufficient_data";
    }
    return "unknown";
}

double round_log_ratio(const std::vector<double>& a, const std::vector<double>& b) {
    const double ma = median_of(a), mb = median_of(b);
    if (!(ma > 0) || !(mb > 0)) return 0;
    return std::log(mb) - std::log(ma);
}

std::vector<double> signed_rank_cdf(uint32_t n) {
    // Each rank i enters W+ or not with probability 1/2: the distribution of W+ by convolution.
    const size_t top = static_cast<size_t>(n) * (n + 1) / 2;
    std::vector<double> p(top + 1, 0.0);
    p[0] = 1;
    size_t reach = 0;
    for (uint32_t rank = 1; rank <= n; ++rank) {
        reach += rank;
        for (size_t w = reach; w >= rank; --w) p[w] = 0.5 * (p[w] + p[w - rank]);
        for (size_t w = rank; w-- > 0;) p[w] *= 0.5;
    }
    for (size_t w = 1; w <= top; ++w) p[w] += p[w - 1];
    return p;
}

namespace {

std::vector<double> sorted_walsh_averages(const std::vector<double>& values) {
    const size_t n = values.size();
    std::vector<double> walsh;
    walsh.reserve(n * (n + 1) / 2);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i; j < n; ++j) walsh.push_back(0.5 * (values[i] + values[j]));
    std::sort(walsh.begin(), walsh.end());
    return walsh;
}

void judge(RatioEstimate& estimate, double threshold) {
    if (estimate.ci_low > 1 && estimate.ratio > 1 + threshold)
        estimate.verdict = RatioVerdict::slower;
    else if (estimate.ci_high < 1 && estimate.ratio < 1 - threshold)
        estimate.verdict = RatioVerdict::faster;
    else if (estimate.ci_low >= 1 - threshold && estimate.ci_high <= 1 + threshold)
        estimate.verdict = RatioVerdict::same;
    else
        estimate.verdict = RatioVerdict::unresolved;
}

}  // namespace

double hodges_lehmann_centre(const std::vector<double>& values) {
    if (values.empty()) return 0;
    return quantile_of_sorted(sorted_walsh_averages(values), 0.5);
}

RatioEstimate estimate_blocked_ratio(const std::vector<std::vector<double>>& blocks,
                                     const InterleavedOptions& options) {
    std::vector<double> centres;
    uint32_t rounds = 0;
    for (const auto& block : blocks) {
        rounds += static_cast<uint32_t>(block.size());
        if (!block.empty()) centres.push_back(hodges_lehmann_centre(block));
    }
    if (blocks.size() == 1) return estimate_ratio(blocks.front(), options);
    RatioEstimate estimate;
    estimate.rounds = rounds;
    if (centres.size() < 2) return estimate;
    const double k = static_cast<double>(centres.size());
    double mean = 0;
    for (double c : centres) mean += c / k;
    double squares = 0;
    for (double c : centres) squares += (c - mean) * (c - mean);
    const double standard_error = std::sqrt(squares / (k - 1) / k);
    const boost::math::students_t t(k - 1);
    const double half_width =
        boost::math::quantile(boost::math::complement(t, (1 - options.confidence) / 2)) * standard_error;
    estimate.ratio = std::exp(mean);
    estimate.ci_low = std::exp(mean - half_width);
    estimate.ci_high = std::exp(mean + half_width);
    estimate.coverage = options.confidence;
    judge(estimate, options.relative_threshold);
    return estimate;
}

RatioEstimate estimate_ratio(const std::vector<double>& log_ratios, const InterleavedOptions& options) {
    RatioEstimate estimate;
    const auto n = static_cast<uint32_t>(log_ratios.size());
    estimate.rounds = n;
    if (n == 0) return estimate;
    const std::vector<double> walsh = sorted_walsh_averages(log_ratios);
    estimate.ratio = std::exp(quantile_of_sorted(walsh, 0.5));
    // The largest c with P(W+ <= c) <= tail: the interval is [walsh_(c+1), walsh_(M-c)].
    const double tail = (1 - options.confidence) / 2;
    const std::vector<double> cdf = signed_rank_cdf(n);
    size_t c = 0;
    bool exists = false;
    while (c < cdf.size() && cdf[c] <= tail * (1 + 1e-12)) {
        exists = true;
        ++c;
    }
    if (!exists) return estimate;  // too few rounds for an interval at this confidence
    const size_t m = walsh.size();
    const size_t below = c - 1;  // P(W+ <= below) <= tail
    estimate.ci_low = std::exp(walsh[below]);
    estimate.ci_high = std::exp(walsh[m - 1 - below]);
    estimate.coverage = 1 - 2 * cdf[below];
    judge(estimate, options.relative_threshold);
    return estimate;
}

bool wants_more_rounds(const RatioEstimate& estimate, const InterleavedOptions& options) {
    if (estimate.rounds < options.min_rounds || estimate.verdict == RatioVerdict::insufficient_data)
        return estimate.rounds < options.max_rounds;
    if (estimate.rounds >= options.max_rounds) return false;
    const double half_width = 0.5 * (std::log(estimate.ci_high) - std::log(estimate.ci_low));
    return half_width > options.target_half_width;
}

}  // namespace asb::measure
