#include "isolation/interleave.hpp"

#include <algorithm>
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

void Interleaver::next_rounds(Turn& a, Turn& b, MetricRounds& metric, const volatile std::sig_atomic_t& stop) {
    const std::string name = a.metric;
    const auto start = std::chrono::steady_clock::now();
    std::vector<double>& log_ratios = metric.blocks.back();
    const bool blocked = options_.blocks > 1;
    for (;;) {
        log_ratios.push_back(measure::round_log_ratio(a.samples, b.samples));
        metric.a_medians.push_back(measure::median_of(a.samples));
        metric.b_medians.push_back(measure::median_of(b.samples));
        bool more = false;
        if (blocked) {
            more = log_ratios.size() < options_.rounds_per_block;
        } else {
            // The time limit never cuts a metric below the rounds an interval needs (as a steady-state
            // timing always takes its minimum repetitions).
            const measure::RatioEstimate estimate = measure::estimate_ratio(log_ratios, options_);
            more = measure::wants_more_rounds(estimate, options_) &&
                   (estimate.rounds < options_.min_rounds || seconds_since(start) < metric_seconds_);
        }
        // Each side works alone, until its next round or the end of the case; who goes first
        // alternates (A B, B A, ...), so that what the first of a pair leaves the second (a warm
        // cache, a clock that has risen) favours neither side.
        if (log_ratios.size() % 2 == 1) {
            b = b_.next_turn(more, stop);
            a = a_.next_turn(more, stop);
        } else {
            a = a_.next_turn(more, stop);
            b = b_.next_turn(more, stop);
        }
        if (!more || !a.round || !b.round || a.metric != name || b.metric != name) return;
    }
}

void Interleaver::run_block(size_t index, size_t block, InterleavedCase& out, std::vector<std::string>& order,
                            std::map<std::string, MetricRounds>& rounds, const volatile std::sig_atomic_t& stop) {
    if (block > 0) {  // a fresh pair of processes: each side's process effect varies between blocks
        a_.finish();
        b_.finish();
    }
    Turn a = a_.start(index, stop);
    Turn b = b_.start(index, stop);
    while (a.round || b.round) {
        if (stop) break;
        if (a.round && b.round && a.metric == b.metric) {
            if (!rounds.count(a.metric)) order.push_back(a.metric);
            MetricRounds& metric = rounds[a.metric];
            metric.blocks.resize(block + 1);
            next_rounds(a, b, metric, stop);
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
    if (block == 0) {
        out.a = std::move(a.ended);
        out.b = std::move(b.ended);
    } else if (a.ended.result.verdict != out.a.result.verdict || b.ended.result.verdict != out.b.result.verdict) {
        if (out.diverged.empty())
            out.diverged = "block " + std::to_string(block + 1) + " ended A " +
                           std::string(result::to_string(a.ended.result.verdict)) + ", B " +
                           std::string(result::to_string(b.ended.result.verdict)) + " where block 1 ended A " +
                           std::string(result::to_string(out.a.result.verdict)) + ", B " +
                           std::string(result::to_string(out.b.result.verdict));
    }
    out.interrupted = out.interrupted || a.ended.interrupted || b.ended.interrupted || stop;
}

InterleavedCase Interleaver::run(size_t index, const volatile std::sig_atomic_t& stop) {
    InterleavedCase out;
    std::vector<std::string> order;
    std::map<std::string, MetricRounds> rounds;
    for (size_t block = 0; block < std::max<uint32_t>(options_.blocks, 1) && !out.interrupted; ++block)
        run_block(index, block, out, order, rounds, stop);
    for (const std::string& metric : order) {
        const MetricRounds& m = rounds[metric];
        out.metrics.push_back(row_of(cases_.at(index).second.name, metric,
                                     measure::estimate_blocked_ratio(m.blocks, options_), m.a_medians, m.b_medians));
    }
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
