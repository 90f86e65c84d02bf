// The one rule both comparisons of timings end with (statistics.cpp against a baseline's samples,
// run_noise.cpp against its runs): a change is a regression or an improvement only when it is
// significant (p < alpha) and larger than the threshold that matters. Internal to asb_measure.
#pragma once

#include "measure/statistics.hpp"

namespace asb::measure {

inline ChangeVerdict significant_change(double p_value, double relative_change, double alpha,
                                        double relative_threshold) {
    if (p_value < alpha) {
        if (relative_change > relative_threshold) return ChangeVerdict::regression;
        if (relative_change < -relative_threshold) return ChangeVerdict::improvement;
    }
    return ChangeVerdict::unchanged;
}

}  // namespace asb::measure
