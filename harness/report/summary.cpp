// summary.md: what a person reads first after a run.

#include <map>

#include "io/text_format.hpp"
#include "report/detail.hpp"
#include "report/report.hpp"

namespace asb::report {

namespace {

using result::CaseResult;
using result::RunResult;

// A table cell: no line breaks, pipes escaped.
std::string cell(std::string_view text) {
    std::string out;
    for (char c : detail::sanitize_utf8(text)) {
        if (c == '|') {
            out += "\\|";
        } else if (c == '\n' || c == '\r' || c == '\t') {
            out += ' ';
        } else if (static_cast<unsigned char>(c) < 0x20) {
            out += '?';
        } else {
            out += c;
        }
    }
    return out;
}

// Inline text outside tables: one line.
std::string inline_text(std::string_view text) {
    return cell(text);
}

std::string change_cell(const std::vector<result::BaselineChange>& changes, const std::string& case_name) {
    std::string text;
    for (const auto& change : changes) {
        if (change.case_name != case_name || !change.informative) continue;
        if (!text.empty()) text += "; ";
        text += change.regression ? "**regression** " : "";
        text += change.kind + ": " + change.text;
    }
    return text.empty() ? std::string("unchanged") : text;
}

std::string attention_section(const RunResult& run) {
    std::string out;
    auto heading = [&](const char* title) {
        if (out.empty()) out += "## Needs attention\n\n";
        out += std::string("### ") + title + "\n\n";
    };
    bool any_problem = false;
    for (const auto& case_result : run.cases) {
        if (!detail::verdict_is_bad(case_result.verdict)) continue;
        if (!any_problem) heading("Failed or regressed");
        any_problem = true;
        out += "- **" + inline_text(case_result.name) + "**: " + std::string(result::to_string(case_result.verdict)) +
               (case_result.reason.empty() ? "" : " - " + inline_text(case_result.reason)) + "\n";
        for (const auto& line : detail::change_lines(case_result, true)) out += "  - regression: " + inline_text(line) + "\n";
        for (const auto& line : detail::first_mismatch_lines(case_result, 3, true)) out += "  - " + inline_text(line) + "\n";
        for (const auto& message : case_result.validation_messages) out += "  - validation: " + inline_text(message) + "\n";
        out += "  - file: `" + inline_text(case_result.file) + "`\n";
    }
    if (any_problem) out += "\n";
    bool any_warning = false;
    for (const auto& case_result : run.cases) {
        const std::string warnings = detail::warnings_text(case_result);
        if (warnings.empty()) continue;
        if (!any_warning) heading("Warned (SHOULD rules; failures under --strict)");
        any_warning = true;
        out += "- " + inline_text(case_result.name) + ": " + inline_text(warnings) + "\n";
    }
    if (any_warning) out += "\n";
    bool any_improvement = false;
    for (const auto& case_result : run.cases) {
        for (const auto& line : detail::change_lines(case_result, false)) {
            if (!any_improvement) heading("Improved (reported, not failed)");
            any_improvement = true;
            out += "- " + inline_text(case_result.name) + ": " + inline_text(line) + "\n";
        }
    }
    if (any_improvement) out += "\n";
    return out;
}

std::string cases_table(const RunResult& run) {
    const std::vector<result::BaselineChange>* changes = run.baseline ? &run.baseline->changes : nullptr;
    std::string out = "## Cases\n\n";
    if (run.cases.empty()) return out + "No case ran.\n\n";
    out += "| Case | Tier | Verdict | Warnings | Build rate (tri/s) | Trace rate (rays/s) | Bytes/primitive | "
           "Structure size | Compaction ratio | Timing error | Mismatches |";
    if (changes) out += " Change against baseline |";
    out += "\n|---|---|---|---|---|---|---|---|---|---|---|";
    if (changes) out += "---|";
    out += "\n";
    for (const auto& case_result : run.cases) {
        const auto metrics = detail::key_metrics(case_result);
        auto range = [](const std::optional<detail::ValueRange>& value, std::string (*format)(double)) {
            return value ? detail::format_range(*value, format) : std::string("-");
        };
        std::string timing = "-";
        if (metrics.timing_error) {
            timing = detail::format_percent(*metrics.timing_error);
            if (!metrics.timing_targets_reached) timing += " (target missed)";
        }
        std::string verdict(result::to_string(case_result.verdict));
        if (detail::verdict_is_bad(case_result.verdict)) verdict = "**" + verdict + "**";
        const std::string warnings = detail::warnings_text(case_result);
        out += "| " + cell(case_result.name) + " | " + cell(case_result.tier) + " | " + verdict + " | " +
               (warnings.empty() ? std::string("-") : cell(warnings)) + " | " + range(metrics.build_rate, detail::format_si) +
               " | " + range(metrics.trace_rate, detail::format_si) + " | " +
               range(detail::bytes_per_primitive(case_result), detail::format_si) + " | " +
               (metrics.structure_bytes ? io::format_bytes(*metrics.structure_bytes) : std::string("-")) + " | " +
               range(metrics.compaction_ratio, detail::format_ratio) + " | " + timing + " | " +
               std::to_string(metrics.mismatches) + " |";
        if (changes) out += std::string(" ") + cell(change_cell(*changes, case_result.name)) + " |";
        out += "\n";
    }
    return out + "\n";
}

std::string changes_section(const RunResult& run) {
    std::string out = "## Changes against the baseline\n\n";
    if (!run.baseline) return out + "No baseline comparison was made.\n";
    const auto& changes = run.baseline->changes;
    out += "Baseline `" + inline_text(run.baseline->baseline_key) + "` (" + std::to_string(run.baseline->runs) +
           " run(s)), " + inline_text(run.baseline->path) + ".\n\n";
    std::size_t regressions = 0, uninformative = 0;
    for (const auto& change : changes) {
        regressions += change.regression ? 1 : 0;
        uninformative += change.informative ? 0 : 1;
    }
    if (changes.size() == uninformative) {
        out += "No change against the baseline";
    } else {
        out += std::to_string(changes.size() - uninformative) + " change(s), " + std::to_string(regressions) +
               " regression(s).\n\n| Case | Kind | Change | Regression |\n|---|---|---|---|\n";
        for (const auto& change : changes) {
            if (!change.informative) continue;
            out += "| " + cell(change.case_name) + " | " + cell(change.kind) + " | " + cell(change.text) + " | " +
                   (change.regression ? "**yes**" : "no") + " |\n";
        }
        out += "\n";
    }
    if (uninformative > 0)
        out += (changes.size() == uninformative ? "; " : "") + std::to_string(uninformative) +
               " uninformative (cases this run did not select, timings without figures on one side): listed in "
               "results.json";
    return out + (changes.size() == uninformative || uninformative > 0 ? ".\n" : "");
}

std::string ab_section(const RunResult& run) {
    if (!run.ab) return {};
    const auto& ab = *run.ab;
    std::string out = "## A/B: B over A\n\n- A: " + inline_text(ab.a_label) + " (" + inline_text(ab.a_device.name) +
                      ", driver " + inline_text(ab.a_device.driver_version) + "; results in a/results.json)\n- B: " +
                      inline_text(ab.b_label) + " (this run)\n- " + detail::format_double("%.3g", 100 * ab.confidence) +
                      "% intervals from interleaved rounds; slower or faster beyond " +
                      detail::format_double("%.3g", 100 * ab.threshold) + "%\n\n";
    if (ab.metrics.empty()) return out + "No metric was timed by both sides.\n\n";
    out += "| Case | Metric | A median | B median | B/A | Interval | Rounds | Verdict |\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& m : ab.metrics) {
        std::string verdict = m.verdict == "slower" ? "**slower**" : m.verdict;
        out += "| " + cell(m.case_name) + " | " + cell(m.metric) + " | " + detail::format_seconds(m.a_median) + " | " +
               detail::format_seconds(m.b_median) + " | " + detail::format_double("%.4f", m.ratio) + " | " +
               detail::format_double("%.4f", m.ci_low) + " .. " + detail::format_double("%.4f", m.ci_high) + " | " +
               std::to_string(m.rounds) + " | " + verdict + " |\n";
    }
    return out + "\n";
}

}  // namespace

std::string summary_markdown(const RunResult& run) {
    std::string out;
    out += "# asbench run " + inline_text(run.run_id) + "\n\n";
    if (!run.complete) {
        out += "> **INCOMPLETE RUN**: the run was interrupted; only " + std::to_string(run.cases.size()) +
               " case(s) finished and the verdicts below are not the whole suite.\n\n";
    }
    out += "- Device: " + inline_text(run.device.name) + " (driver " + inline_text(run.device.driver_name) + " " +
           inline_text(run.device.driver_version) + ", Vulkan " + inline_text(run.device.api_version) + ")\n";
    out += "- Baseline key: " + inline_text(run.device.baseline_key) + "\n";
    out += "- Started: " + inline_text(run.started_utc) + ", duration " + detail::format_seconds(run.duration_seconds) +
           "\n";
    out += "- asbench " + inline_text(run.asbench_version) +
           (run.asbench_commit.empty() ? "" : " (commit " + inline_text(run.asbench_commit) + ")") + ": `" +
           inline_text(run.command_line) + "`\n";
    if (run.shard)
        out += "- Shard " + std::to_string(run.shard->index) + " of " + std::to_string(run.shard->count) + " (0-based) of " +
               std::to_string(run.shard->selected_cases) + " selected case(s)\n";
    const std::string counts = detail::verdict_counts(run.cases);
    out += "- Cases: " + std::to_string(run.cases.size()) + (counts.empty() ? "" : ": " + counts) + "\n\n";
    out += attention_section(run);
    out += ab_section(run);
    out += cases_table(run);
    out += changes_section(run);
    return out;
}

}  // namespace asb::report
