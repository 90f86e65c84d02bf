#include "measure/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "measure/change_verdict.hpp"

namespace asb::measure {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

double log_binomial_coefficient(uint64_t n, uint64_t k) {
    return std::lgamma(static_cast<double>(n) + 1) - std::lgamma(static_cast<double>(k) + 1) -
           std::lgamma(static_cast<double>(n - k) + 1);
}

double log_binomial_pmf(uint64_t i, uint64_t n, double p) {
    return log_binomial_coefficient(n, i) + static_cast<double>(i) * std::log(p) +
           static_cast<double>(n - i) * std::log1p(-p);
}

double standard_normal_upper_tail(double z) {
    return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// z with P(Z > z) = tail, by bisection (monotone, no table needed).
double standard_normal_upper_quantile(double tail) {
    double low = -40, high = 40;
    for (int iteration = 0; iteration < 200; ++iteration) {
        double middle = 0.5 * (low + high);
        if (standard_normal_upper_tail(middle) > tail)
            low = middle;
        else
            high = middle;
    }
    return 0.5 * (low + high);
}

double relative_half_width(double low, double high, double median) {
    double half_width = (high - low) / 2;
    if (median > 0) return half_width / median;
    return half_width == 0 ? 0 : infinity;
}

// Coefficients of the Gaussian binomial [m + n choose m]_q: entry u counts the orderings of m
// values of one sample among n of the other with U = u. Integers, exact in doubles below 2^53.
std::vector<double> u_statistic_counts(size_t m, size_t n) {
    if (m > n) std::swap(m, n);
    std::vector<double> coefficients{1.0};    // the polynomial 1
    coefficients.resize(m * n + m + 1, 0.0);  // room for the product before each division
    size_t degree = 0;
    for (size_t i = 1; i <= m; ++i) {
        // multiply by (1 - q^(n+i))
        size_t shift = n + i;
        size_t new_degree = degree + shift;
        for (size_t u = new_degree + 1; u-- > shift;) coefficients[u] -= coefficients[u - shift];
        // divide by (1 - q^i): c[u] += c[u - i]
        for (size_t u = i; u <= new_degree; ++u) coefficients[u] += coefficients[u - i];
        degree = new_degree - i;
    }
    coefficients.resize(degree + 1);
    return coefficients;
}

}  // namespace

double binomial_cdf(uint64_t k, uint64_t n, double p) {
    if (k >= n) return 1;
    if (p <= 0) return 1;
    if (p >= 1) return 0;
    std::vector<double> log_terms;
    log_terms.reserve(k + 1);
    double largest = -infinity;
    for (uint64_t i = 0; i <= k; ++i) {
        log_terms.push_back(log_binomial_pmf(i, n, p));
        largest = std::max(largest, log_terms.back());
    }
    double sum = 0;
    for (double term : log_terms) sum += std::exp(term - largest);
    return std::min(1.0, std::exp(largest + std::log(sum)));
}

uint64_t binomial_quantile(double q, uint64_t n, double p) {
    if (p <= 0) return 0;
    if (p >= 1) return n;
    double cumulative = 0;
    for (uint64_t k = 0; k < n; ++k) {
        cumulative += std::exp(log_binomial_pmf(k, n, p));
        if (cumulative >= q) return k;
    }
    return n;
}

MedianInterval median_interval_ranks(size_t n, double confidence, IntervalMethod method) {
    MedianInterval interval;
    if (n == 0) return interval;
    const double tail = (1 - confidence) / 2;
    if (method == IntervalMethod::automatic)
        method =
            n <= exact_binomial_limit ? IntervalMethod::exact_binomial : IntervalMethod::normal_approximation;
    if (method == IntervalMethod::exact_binomial) {
        // P(B <= j) for j = 0, 1, ... accumulated in log space; keep the last j whose tail fits.
        const double tolerance = 1e-12;
        double cumulative = 0;
        double log_term = static_cast<double>(n) * std::log(0.5);  // log P(B = 0)
        for (size_t j = 0; j < (n + 1) / 2; ++j) {
            if (j > 0) log_term += std::log(static_cast<double>(n - j + 1) / static_cast<double>(j));
            double next = cumulative + std::exp(log_term);
            if (next > tail * (1 + tolerance)) break;
            cumulative = next;
            interval.exists = true;
            interval.lower_rank = j + 1;
            interval.coverage = 1 - 2 * cumulative;
        }
    } else {
        const double z = standard_normal_upper_quantile(tail);
        const double half_n = static_cast<double>(n) / 2, sd = std::sqrt(static_cast<double>(n)) / 2;
        double rank = std::floor(half_n + 0.5 - z * sd);
        if (rank >= 1) {
            interval.exists = true;
            interval.lower_rank = static_cast<size_t>(rank);
            interval.coverage = 1 - 2 * standard_normal_upper_tail((half_n - (rank - 0.5)) / sd);
        }
    }
    if (interval.exists) interval.upper_rank = n - interval.lower_rank + 1;
    return interval;
}

double median_of(std::vector<double> values) {
    if (values.empty()) return 0;
    size_t middle = values.size() / 2;
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle), values.end());
    double upper = values[middle];
    if (values.size() % 2 == 1) return upper;
    double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle));
    return (lower + upper) / 2;
}

double quantile_of_sorted(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) return 0;
    double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
    size_t below = static_cast<size_t>(std::floor(position));
    if (below + 1 >= sorted.size()) return sorted.back();
    double fraction = position - static_cast<double>(below);
    return sorted[below] + fraction * (sorted[below + 1] - sorted[below]);
}

double relative_error_of_sorted(const std::vector<double>& sorted) {
    MedianInterval interval = median_interval_ranks(sorted.size());
    if (!interval.exists) return infinity;
    return relative_half_width(sorted[interval.lower_rank - 1], sorted[interval.upper_rank - 1],
                               quantile_of_sorted(sorted, 0.5));
}

TimingStats summarize(std::vector<double> samples) {
    TimingStats stats;
    stats.samples = std::move(samples);
    const size_t n = stats.samples.size();
    stats.relative_error = infinity;
    if (n == 0) return stats;

    std::vector<double> sorted = stats.samples;
    std::sort(sorted.begin(), sorted.end());
    stats.median = quantile_of_sorted(sorted, 0.5);
    std::vector<double> deviations;
    deviations.reserve(n);
    for (double sample : sorted) deviations.push_back(std::fabs(sample - stats.median));
    stats.mad = median_of(std::move(deviations));

    MedianInterval interval = median_interval_ranks(n);
    if (interval.exists) {
        stats.ci_low = sorted[interval.lower_rank - 1];
        stats.ci_high = sorted[interval.upper_rank - 1];
        stats.ci_coverage = interval.coverage;
        stats.relative_error = relative_half_width(stats.ci_low, stats.ci_high, stats.median);
    } else {
        stats.ci_low = sorted.front();
        stats.ci_high = sorted.back();
        stats.ci_coverage = 1 - 2 * std::pow(0.5, static_cast<double>(n));
    }

    const double q1 = quantile_of_sorted(sorted, 0.25), q3 = quantile_of_sorted(sorted, 0.75);
    const double fence_width = 1.5 * (q3 - q1);
    for (size_t i = 0; i < n; ++i) {
        double sample = stats.samples[i];
        if (sample < q1 - fence_width || sample > q3 + fence_width)
            stats.outliers.push_back(static_cast<uint32_t>(i));
    }
    return stats;
}

MannWhitneyResult mann_whitney_u(const std::vector<double>& first, const std::vector<double>& second,
                                 TestMethod method) {
    MannWhitneyResult result;
    const size_t n1 = first.size(), n2 = second.size();
    if (n1 == 0 || n2 == 0) return result;

    std::vector<std::pair<double, bool>> combined;  // value, from the first sample
    combined.reserve(n1 + n2);
    for (double value : first) combined.emplace_back(value, true);
    for (double value : second) combined.emplace_back(value, false);
    std::sort(combined.begin(), combined.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });

    double rank_sum_first = 0, tie_term = 0;
    for (size_t begin = 0; begin < combined.size();) {
        size_t end = begin + 1;
        while (end < combined.size() && combined[end].first == combined[begin].first) ++end;
        double tied = static_cast<double>(end - begin);
        double midrank = (static_cast<double>(begin + 1) + static_cast<double>(end)) / 2;
        for (size_t i = begin; i < end; ++i)
            if (combined[i].second) rank_sum_first += midrank;
        if (end - begin > 1) {
            result.ties = true;
            tie_term += tied * tied * tied - tied;
        }
        begin = end;
    }
    const double size1 = static_cast<double>(n1), size2 = static_cast<double>(n2);
    result.u_first = rank_sum_first - size1 * (size1 + 1) / 2;
    result.u_second = size1 * size2 - result.u_first;

    if (method == TestMethod::automatic)
        method = (n1 <= mann_whitney_exact_limit && n2 <= mann_whitney_exact_limit && !result.ties)
                     ? TestMethod::exact
                     : TestMethod::normal_approximation;

    if (method == TestMethod::exact) {
        if (result.ties)
            throw std::invalid_argument("mann_whitney_u: the exact test needs distinct values (ties found)");
        std::vector<double> counts = u_statistic_counts(n1, n2);
        double total = 0;
        for (double count : counts) total += count;
        size_t smaller_u = static_cast<size_t>(std::min(result.u_first, result.u_second));
        double lower_tail = 0;
        for (size_t u = 0; u <= smaller_u && u < counts.size(); ++u) lower_tail += counts[u];
        result.p_value = std::min(1.0, 2 * lower_tail / total);
        result.exact = true;
        return result;
    }

    const double total_size = size1 + size2;
    const double mean = size1 * size2 / 2;
    const double variance =
        size1 * size2 / 12 * ((total_size + 1) - tie_term / (total_size * (total_size - 1)));
    if (variance <= 0) return result;  // every value equal: no evidence of a shift
    result.z = std::max(0.0, std::fabs(result.u_first - mean) - 0.5) / std::sqrt(variance);
    result.p_value = std::min(1.0, std::erfc(result.z / std::sqrt(2.0)));
    return result;
}

double mann_whitney_min_p_value(size_t n1, size_t n2) {
    if (n1 == 0 || n2 == 0) return 1;
    return std::min(1.0, 2 * std::exp(-log_binomial_coefficient(n1 + n2, n1)));
}

double hodges_lehmann_shift(const std::vector<double>& first, const std::vector<double>& second) {
    std::vector<double> differences;
    differences.reserve(first.size() * second.size());
    for (double a : first)
        for (double b : second) differences.push_back(b - a);
    return median_of(std::move(differences));
}

RegressionOptions regression_options_for(bool cpu_implementation) {
    RegressionOptions options;
    options.relative_threshold = cpu_implementation ? cpu_implementation_threshold : gpu_threshold;
    return options;
}

std::string_view to_string(ChangeVerdict verdict) {
    switch (verdict) {
        case ChangeVerdict::regression:
            return "regression";
        case ChangeVerdict::improvement:
            return "improvement";
        case ChangeVerdict::unchanged:
            return "unchanged";
        case ChangeVerdict::insufficient_data:
            return "insufficient_data";
    }
    return "unknown";
}

TimingChange compare_timings(const TimingStats& baseline, const TimingStats& current,
                             const RegressionOptions& options) {
    TimingChange change;
    change.baseline_samples = baseline.samples.size();
    change.current_samples = current.samples.size();
    change.baseline_median = median_of(baseline.samples);
    change.current_median = median_of(current.samples);
    const size_t needed = std::max<size_t>(options.min_samples, 1);
    if (change.baseline_samples < needed || change.current_samples < needed) return change;
    if (!(change.baseline_median > 0)) return change;
    if (mann_whitney_min_p_value(change.baseline_samples, change.current_samples) >= options.alpha)
        return change;

    MannWhitneyResult test = mann_whitney_u(baseline.samples, current.samples);
    change.p_value = test.p_value;
    change.exact_test = test.exact;
    change.shift_seconds = hodges_lehmann_shift(baseline.samples, current.samples);
    change.relative_change = change.shift_seconds / change.baseline_median;
    change.verdict = significant_change(change.p_value, change.relative_change, options.alpha,
                                        options.relative_threshold);
    return change;
}

}  // namespace asb::measure
