#include "isolation/interleave.hpp"

#include <chrono>

#include "measure/statistics.hpp"

namespace asb::isolation {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

result::AbMetric row_of(const std::string& case_name, const std::string& metric, const measure::RatioEstimate& e,
                        const std::vector<double>& a_medians, const std::vector<double>& b_medians) {
    result::AbMetric row;
    row.case_name = case_name;
    row.metric = metric;
    row.verdict = std::string(measure::to_string(e.verdict));
    row.ratio = e.ratio;
    row.ci_low = e.ci_low;
    row.ci_high = e.ci_high;
    row.coverage = e.coverage;
    row.rounds = e.rounds;
    row.a_median = measure::median_of(a_medians);
    row.b_median = measure::median_of(b_medians);
    return row;
}

}  // namespace

Interleaver::Interleaver(const std::vector<std::pair<std::filesystem::path, model::Case>>& cases,
                         const WorkerOptions& a, const WorkerOptions& b, const measure::InterleavedOptions& options,
                         double metric_seconds)
    : cases_(cases), a_(cases, a), b_(cases, b), options_(options), metric_seconds_(metric_seconds) {}

std::pair<DeviceProbe, DeviceProbe> Interleaver::probe() {
    return {a_.probe(), b_.probe()};
}

void Interleaver::next_rounds(const std::string& case_name, Turn& a, Turn& b, InterleavedCase& out,
                              const volatile std::sig_atomic_t& stop) {
    const std::string metric = a.metric;
    const auto start = std::chrono::steady_clock::now();
    std::vector<double> log_ratios, a_medians, b_medians;
    for (;;) {
        log_ratios.push_back(measure::round_log_ratio(a.samples, b.samples));
        a_medians.push_back(measure::median_of(a.samples));
        b_medians.push_back(measure::median_of(b.samples));
        const measure::RatioEstimate estimate = measure::estimate_ratio(log_ratios, options_);
        // The time limit never cuts a metric below the rounds an interval needs (as a steady-state
        // timing always takes its minimum repetitions).
        const bool more = measure::wants_more_rounds(estimate, options_) &&
                          (estimate.rounds < options_.min_rounds || seconds_since(start) < metric_seconds_);
        if (!more) out.metrics.push_back(row_of(case_name, metric, estimate, a_medians, b_medians));
        // A's turn, then B's: each works alone, until its next round or the end of the case.
        a = a_.next_turn(more, stop);
        b = b_.next_turn(more, stop);
        if (!more || !a.round || !b.round || a.metric != metric || b.metric != metric) return;
    }
}

InterleavedCase Interleaver::run(size_t index, const volatile std::sig_atomic_t& stop) {
    InterleavedCase out;
    Turn a = a_.start(index, stop);
    Turn b = b_.start(index, stop);
    while (a.round || b.round) {
        if (stop) break;
        if (a.round && b.round && a.metric == b.metric) {
            next_rounds(cases_.at(index).second.name, a, b, out, stop);
            continue;
        }
        // The sides are at different points (one skipped or failed a step the other timed): each
        // finishes its case alone, its rounds unpaired.
        if (out.diverged.empty())
            out.diverged = "side A " + (a.round ? "timed " + a.metric : std::string("ended")) + " where side B " +
                           (b.round ? "timed " + b.metric : std::string("ended"));
        if (a.round) a = a_.next_turn(false, stop);
        if (b.round) b = b_.next_turn(false, stop);
    }
    out.a = std::move(a.ended);
    out.b = std::move(b.ended);
    out.interrupted = out.a.interrupted || out.b.interrupted || stop;
    return out;
}

std::optional<std::string> Interleaver::finish() {
    auto a = a_.finish(), b = b_.finish();
    if (a && b) return "side A: " + *a + "; side B: " + *b;
    if (a) return "side A: " + *a;
    if (b) return "side B: " + *b;
    return std::nullopt;
}

}  // namespace asb::isolation
