#include "measure/run_noise.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

#include "measure/change_verdict.hpp"

namespace asb::measure {
namespace {

bool usable(double median) {
    return std::isfinite(median) && median > 0;
}

// z of the 95% interval's half width: a standard error is the half width (in logs) over this.
double z_95() {
    static const double z = boost::math::quantile(boost::math::normal(), 0.975);
    return z;
}

}  // namespace

RunNoiseOptions run_noise_options_for(bool cpu_implementation) {
    RunNoiseOptions options;
    options.prior = cpu_implementation ? cpu_run_noise : gpu_run_noise;
    options.relative_threshold = cpu_implementation ? cpu_implementation_threshold : gpu_threshold;
    return options;
}

double log_standard_error(const RunFigure& figure) {
    if (!(figure.ci_low > 0) || !(figure.ci_high > figure.ci_low) || !std::isfinite(figure.ci_high)) return 0;
    return (std::log(figure.ci_high) - std::log(figure.ci_low)) / (2 * z_95());
}

RunChange compare_with_runs(const std::vector<RunFigure>& baseline, const RunFigure& current,
                            const RunNoiseOptions& options) {
    RunChange change;
    std::vector<double> logs;
    double within = 0;  // mean squared within-run standard error of the baseline runs
    for (const RunFigure& run : baseline) {
        if (!usable(run.median)) continue;
        logs.push_back(std::log(run.median));
        within += std::pow(log_standard_error(run), 2);
    }
    change.baseline_runs = logs.size();
    if (logs.empty() || !usable(current.median)) return change;
    const double k = static_cast<double>(logs.size());
    within /= k;
    double mean = 0;
    for (double x : logs) mean += x;
    mean /= k;
    double squares = 0;
    for (double x : logs) squares += (x - mean) * (x - mean);
    const double nu0 = options.prior.degrees_of_freedom, tau0 = options.prior.relative_sd;
    const double nu = nu0 + (k - 1);
    if (!(nu > 0)) return change;
    const double tau_squared = (nu0 * tau0 * tau0 + squares) / nu;
    const double excess_within = std::max(0.0, std::pow(log_standard_error(current), 2) - within);
    change.sigma = std::sqrt(tau_squared * (1 + 1 / k) + excess_within);
    change.degrees_of_freedom = nu;
    change.baseline_median = std::exp(mean);
    const double d = std::log(current.median) - mean;
    change.relative_change = std::expm1(d);
    if (!(change.sigma > 0)) return change;
    const boost::math::students_t t(nu);
    change.p_value = std::min(1.0, 2 * boost::math::cdf(boost::math::complement(t, std::fabs(d) / change.sigma)));
    const double half_width = boost::math::quantile(boost::math::complement(t, options.alpha / 2)) * change.sigma;
    change.ci_low = std::expm1(d - half_width);
    change.ci_high = std::expm1(d + half_width);
    change.verdict = significant_change(change.p_value, change.relative_change, options.alpha,
                                        options.relative_threshold);
    return change;
}

}  // namespace asb::measure
