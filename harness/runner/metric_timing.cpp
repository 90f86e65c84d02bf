// How a case's timed metrics are measured: the steady state by default (measure_steady), the
// isolated figure beside it where the case asks (check.isolated_timings), and a harness-supplied
// measurer instead of both (asbench_benchmark's Google Benchmark loop, the A/B runner).
#include <algorithm>
#include <chrono>
#include <thread>

#include "runner/case_context.hpp"

namespace asb::runner {
namespace {

void sleep_for(double seconds) {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace

measure::RepeatOptions repeat_options(const RunOptions& options, bool device_is_cpu) {
    measure::RepeatOptions repeat;
    repeat.target_relative_error = options.target_relative_error;
    repeat.time_budget_seconds = options.time_budget_seconds;
    repeat.min_warmup_seconds = options.min_warmup_seconds >= 0
                                    ? options.min_warmup_seconds
                                    : measure::default_min_warmup_seconds(device_is_cpu);
    return repeat;
}

measure::Submission submission_of(const vk::RepetitionTimes& times) {
    return {times.device_seconds, times.cpu_seconds, times.busy_streak_seconds};
}

measure::Submit submit_of(vk::AsBuilder& builder, const vk::RepeatedCommand& command) {
    return [&builder, &command](uint32_t repetitions) { return submission_of(builder.run(command, repetitions)); };
}

bool CaseContext::timed(model::Metric metric) const {
    return std::find(c.check.timed.begin(), c.check.timed.end(), metric) != c.check.timed.end();
}

double CaseContext::time_metric(const std::string& metric, const vk::RepeatedCommand& command) {
    return time_metric(metric, submit_of(builder, command),
                       [this, &command](uint32_t repetitions) { return builder.plain_loop(command, repetitions); });
}

double CaseContext::time_metric(const std::string& metric, const measure::Submit& submit,
                                const measure::PlainLoop& plain_loop, bool device_work) {
    measure::RepeatOptions repeat = repeat_options(options, device.caps().is_cpu);
    if (!device_work) repeat.min_warmup_seconds = 0;  // the CPU reference: no device clocks to raise
    measure::TimingStats stats =
        options.measure ? options.measure(metric, submit, plain_loop) : measure::measure_steady(submit, repeat);
    if (device_work) device_seconds += stats.time_spent;
    const double median = stats.median;
    result.timings[metric] = std::move(stats);
    if (device_work && c.check.isolated_timings && !options.measure) {
        measure::TimingStats isolated =
            measure::measure_isolated(submit, options.isolation_idle_seconds, sleep_for, repeat);
        device_seconds += isolated.time_spent;
        result.timings["isolated:" + metric] = std::move(isolated);
    }
    return median;
}

void CaseContext::record_single(const std::string& metric, double device_seconds_, double cpu_seconds) {
    result.timings[metric] = measure::single_measurement(device_seconds_, cpu_seconds);
}

}  // namespace asb::runner
