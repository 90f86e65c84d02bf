// summary.md: what a person reads first after a run.

#include <map>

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

std::string change_cell(const std::vector<BaselineChangeLine>& changes, const std::string& case_name) {
    std::string text;
    for (const auto& change : changes) {
        if (change.case_name != case_name) continue;
        if (!text.empty()) text += "; ";
        text += change.regression ? "**regression** " : "";
        text += change.kind + ": " + change.text;
    }
    return text.empty() ? std::string("unchanged") : text;
}

}  // namespace

std::string summary_markdown(const RunResult& run, const std::vector<BaselineChangeLine>* changes) {
    std::string out;
    out += "# asbench run " + inline_text(run.run_id) + "\n\n";
    if (!run.complete) {
        out += "> **INCOMPLETE RUN**: the run was interrupted; only " + std::to_string(run.cases.size()) +
               " case(s) finished and the verdicts below are not the whole suite.\n\n";
    }
    out += "- Device: " + inline_text(run.device.name) + " (driver " + inline_text(run.device.driver_name) +
           " " + inline_text(run.device.driver_version) + ", Vulkan " + inline_text(run.device.api_version) +
           ")\n";
    out += "- Baseline key: " + inline_text(run.device.baseline_key) + "\n";
    out += "- Started: " + inline_text(run.started_utc) + ", duration " +
           detail::format_seconds(run.duration_seconds) + "\n";
    out += "- asbench " + inline_text(run.asbench_version) + ": `" + inline_text(run.command_line) + "`\n";

    std::map<result::Verdict, std::size_t> counts;
    for (const auto& case_result : run.cases) ++counts[case_result.verdict];
    out += "- Cases: " + std::to_string(run.cases.size());
    for (result::Verdict verdict : detail::all_verdicts) {
        if (counts[verdict] > 0) {
            out += ", " + std::to_string(counts[verdict]) + " " + std::string(result::to_string(verdict));
        }
    }
    out += "\n\n";

    out += "## Cases\n\n";
    if (run.cases.empty()) {
        out += "No case ran.\n\n";
    } else {
        out +=
            "| Case | Tier | Verdict | Build rate (tri/s) | Trace rate (rays/s) | Structure size | "
            "Compaction ratio "
            "| Timing error | Mismatches |";
        if (changes) out += " Change against baseline |";
        out += "\n|---|---|---|---|---|---|---|---|---|";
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
            out += "| " + cell(case_result.name) + " | " + cell(case_result.tier) + " | " + verdict + " | " +
                   range(metrics.build_rate, detail::format_si) + " | " +
                   range(metrics.trace_rate, detail::format_si) + " | " +
                   (metrics.structure_bytes ? detail::format_bytes(*metrics.structure_bytes)
                                            : std::string("-")) +
                   " | " + range(metrics.compaction_ratio, detail::format_ratio) + " | " + timing + " | " +
                   std::to_string(metrics.mismatches) + " |";
            if (changes) out += std::string(" ") + cell(change_cell(*changes, case_result.name)) + " |";
            out += "\n";
        }
        out += "\n";
    }

    bool any_not_passed = false;
    for (const auto& case_result : run.cases) {
        if (case_result.verdict == result::Verdict::passed) continue;
        if (!any_not_passed) out += "## Cases that did not pass\n\n";
        any_not_passed = true;
        out += "### " + inline_text(case_result.name) + ": " +
               std::string(result::to_string(case_result.verdict)) + "\n\n";
        out += "- File: `" + inline_text(case_result.file) + "`\n";
        if (!case_result.reason.empty()) out += "- Reason: " + inline_text(case_result.reason) + "\n";
        for (const auto& line : detail::first_mismatch_lines(case_result, 5, true)) {
            out += "- " + inline_text(line) + "\n";
        }
        for (const auto& message : case_result.validation_messages) {
            out += "- Validation: " + inline_text(message) + "\n";
        }
        out += "\n";
    }

    out += "## Changes against the baseline\n\n";
    if (!changes) {
        out += "No baseline comparison was made.\n";
    } else if (changes->empty()) {
        out += "No change against the baseline.\n";
    } else {
        std::size_t regressions = 0;
        for (const auto& change : *changes) regressions += change.regression ? 1 : 0;
        out += std::to_string(changes->size()) + " change(s), " + std::to_string(regressions) +
               " regression(s).\n\n";
        out += "| Case | Kind | Change | Regression |\n|---|---|---|---|\n";
        for (const auto& change : *changes) {
            out += "| " + cell(change.case_name) + " | " + cell(change.kind) + " | " + cell(change.text) +
                   " | " + (change.regression ? "**yes**" : "no") + " |\n";
        }
    }
    return out;
}

}  // namespace asb::report
