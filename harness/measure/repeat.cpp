#include "measure/repeat.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace asb::measure {
namespace {

double device_total(const Submission& submission) {
    double total = 0;
    for (double seconds : submission.device_seconds) total += seconds;
    return total;
}

// What a submission costs the budget: the device's work, or the CPU's wait for it where longer.
double cost_of(const Submission& submission) {
    return std::max(submission.cpu_wall_seconds, device_total(submission));
}

Submission checked(const Submit& submit, uint32_t repetitions) {
    Submission submission = submit(repetitions);
    if (submission.device_seconds.size() != repetitions)
        throw std::logic_error("a submission of " + std::to_string(repetitions) + " repetitions returned " +
                               std::to_string(submission.device_seconds.size()) + " times");
    return submission;
}

// Measured submissions shared by the steady and isolated methods: appends samples until the
// target, the budget or the repetition limit, and fills the statistics.
class Collector {
  public:
    Collector(const RepeatOptions& options, double time_spent)
        : options_(options),
          min_(std::max<uint32_t>(options.min_repetitions, 1)),
          max_(std::max(options.max_repetitions, min_)),
          time_spent_(time_spent) {}

    uint32_t remaining() const { return max_ - static_cast<uint32_t>(device_.size()); }

    // Adds one submission; true when measuring should stop.
    bool add(const Submission& submission, double extra_cost = 0) {
        time_spent_ += cost_of(submission) + extra_cost;
        ++submissions_;
        const double per_repetition =
            submission.cpu_wall_seconds / static_cast<double>(std::max<size_t>(submission.device_seconds.size(), 1));
        for (double seconds : submission.device_seconds) {
            device_.push_back(seconds);
            cpu_per_repetition_.push_back(per_repetition);
            sorted_.insert(std::upper_bound(sorted_.begin(), sorted_.end(), seconds), seconds);
        }
        if (device_.size() < min_) return false;
        const double relative_error = relative_error_of_sorted(sorted_);
        curve_.push_back({static_cast<uint32_t>(device_.size()), time_spent_, relative_error});
        if (relative_error <= options_.target_relative_error) {
            target_reached_ = true;
            return true;
        }
        return time_spent_ >= options_.time_budget_seconds || device_.size() >= max_;
    }

    TimingStats finish(TimingMethod method) {
        TimingStats stats = summarize(std::move(device_));
        stats.time_spent = time_spent_;
        stats.target_reached = target_reached_;
        stats.cpu_wall_median = median_of(std::move(cpu_per_repetition_));
        stats.error_curve = std::move(curve_);
        method.submissions = submissions_;
        stats.method = std::move(method);
        return stats;
    }

  private:
    const RepeatOptions& options_;
    uint32_t min_, max_;
    double time_spent_;
    uint32_t submissions_ = 0;
    bool target_reached_ = false;
    std::vector<double> device_, cpu_per_repetition_, sorted_;
    std::vector<ErrorCurvePoint> curve_;
};

uint32_t repetitions_per_submission(double first_repetition_seconds, const RepeatOptions& options) {
    const uint32_t most = std::max<uint32_t>(options.max_repetitions_per_submission, 1);
    if (!(first_repetition_seconds > 0)) return most;
    const double wanted = std::ceil(options.submission_seconds / first_repetition_seconds);
    return static_cast<uint32_t>(std::clamp(wanted, 1.0, static_cast<double>(most)));
}

}  // namespace

TimingMethod warm_up(const Submit& submit, const RepeatOptions& options) {
    TimingMethod method;
    method.kind = "steady";
    // The probe: one repetition alone sizes the submissions; it is the first warm-up.
    Submission probe = checked(submit, 1);
    double warmup_seconds = cost_of(probe);
    const uint32_t per_submission = repetitions_per_submission(probe.device_seconds.front(), options);
    method.repetitions_per_submission = per_submission;
    method.warmup_submissions = 1;
    method.warmup_repetitions = 1;

    // Warm-up: until a submission is no faster than the one before it (a device still warming up
    // gets faster from one submission to the next; once warm, it only scatters), and at least
    // min_warmup_seconds.
    double previous = probe.device_seconds.front();
    const double warmup_limit = options.max_warmup_fraction * options.time_budget_seconds;
    const uint32_t max_submissions = std::max<uint32_t>(options.max_warmup_submissions, 1);
    double busy_streak = probe.busy_streak_seconds;
    for (;;) {
        const double busy = busy_streak >= 0 ? busy_streak : warmup_seconds;
        const bool short_of_minimum = busy < options.min_warmup_seconds;
        if (!short_of_minimum && (method.settled || method.warmup_submissions >= max_submissions ||
                                  warmup_seconds >= warmup_limit))
            break;
        Submission warmup = checked(submit, per_submission);
        const double cost = cost_of(warmup);
        warmup_seconds += cost;
        busy_streak = warmup.busy_streak_seconds;
        ++method.warmup_submissions;
        method.warmup_repetitions += per_submission;
        const double median = median_of(warmup.device_seconds);
        method.warmup_medians.push_back(median);
        method.settled = median >= previous * (1 - options.settle_tolerance);
        previous = median;
        if (short_of_minimum && !(cost > 0)) break;  // costing nothing, it never reaches the minimum
    }
    method.warmup_seconds = warmup_seconds;
    return method;
}

double default_min_warmup_seconds(bool cpu_implementation) {
    return cpu_implementation ? 0.0 : kGpuMinWarmupSeconds;
}

TimingStats measure_steady(const Submit& submit, const RepeatOptions& options) {
    const TimingMethod method = warm_up(submit, options);
    Collector collector(options, method.warmup_seconds);
    while (!collector.add(checked(submit, std::min(method.repetitions_per_submission, collector.remaining())))) {
    }
    return collector.finish(method);
}

TimingStats measure_isolated(const Submit& submit, double idle_seconds, const std::function<void(double)>& idle,
                             const RepeatOptions& options) {
    TimingMethod method;
    method.kind = "isolated";
    method.idle_seconds = idle_seconds;
    Collector collector(options, 0);
    for (;;) {
        idle(idle_seconds);
        if (collector.add(checked(submit, 1), idle_seconds)) break;
    }
    return collector.finish(method);
}

TimingStats single_measurement(double device_seconds, double cpu_wall_seconds) {
    TimingStats stats = summarize({device_seconds});
    stats.cpu_wall_median = cpu_wall_seconds;
    stats.time_spent = std::max(device_seconds, cpu_wall_seconds);
    stats.method.kind = "single";
    stats.method.submissions = 1;
    return stats;
}

}  // namespace asb::measure
