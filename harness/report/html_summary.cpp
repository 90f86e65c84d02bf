// report.html's first screen: what ran where, how many cases of each verdict, then the cases
// that failed or regressed (first mismatch, reproducer, regressions) and those that warned.
#include <algorithm>

#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

using result::Verdict;

// Failed and regressed cases shown in full before the rest are folded away: the first screen
// must leave room for the warned cases.
constexpr std::size_t problems_shown = 4;

std::string started(const std::string& iso) {
    std::string text = iso;
    std::replace(text.begin(), text.end(), 'T', ' ');
    if (!text.empty() && text.back() == 'Z') text.back() = ' ';
    return text.empty() ? "-" : text + "UTC";
}

std::string driver_text(const result::DeviceIdentity& device) {
    std::string text = device.driver_name + " " + device.driver_version;
    if (!device.driver_info.empty() && device.driver_info != device.driver_version)
        text += " \xC2\xB7 " + device.driver_info;
    return text;
}

std::string baseline_text(const RunResult& run) {
    if (!run.baseline) return "not compared with a baseline";
    std::size_t informative = 0, other = 0, regressions = 0;
    for (const auto& change : run.baseline->changes) {
        (change.informative ? informative : other) += 1;
        regressions += change.regression ? 1 : 0;
    }
    return "baseline " + run.baseline->baseline_key + " (" + std::to_string(run.baseline->runs) +
           " runs): " + std::to_string(regressions) + " regression(s), " + std::to_string(informative) +
           " change(s) listed, " + std::to_string(other) + " uninformative counted";
}

std::string identity_table(const PageRuns& page) {
    std::string out =
        "<table class=\"identity\"><tr><th>Run</th><th>Device</th><th>Driver</th><th>Started</th>"
        "<th>Duration</th><th>Cases</th><th>asbench</th><th>Compared with</th></tr>\n";
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        const auto& run = page.runs[r];
        out += "<tr><th>" + escape(page.labels[r]) + "</th><td>" + escape(run.device.name) +
               " <span class=\"dim\">Vulkan " + escape(run.device.api_version) + "</span></td><td>" +
               escape(driver_text(run.device)) + "</td><td>" + escape(started(run.started_utc)) +
               "</td><td>" + escape(format_duration(run.duration_seconds)) + "</td><td>" +
               std::to_string(run.cases.size()) +
               (run.complete ? "" : " <b class=\"incomplete\">INCOMPLETE</b>") + "</td><td title=\"" +
               escape(run.command_line) + "\">" + escape(run.asbench_version) + "</td><td>" +
               escape(baseline_text(run)) + "</td></tr>\n";
    }
    return out + "</table>\n";
}

// One row per run, a column per verdict that occurs, worst first, coloured by verdict.
std::string counts_table(const PageRuns& page) {
    std::vector<Verdict> present;
    for (Verdict verdict : result::verdicts_worst_first()) {
        for (const auto& run : page.runs) {
            const bool any = std::any_of(run.cases.begin(), run.cases.end(),
                                         [&](const CaseResult& c) { return c.verdict == verdict; });
            if (any) {
                present.push_back(verdict);
                break;
            }
        }
    }
    std::string out = "<table class=\"counts\" id=\"verdict-counts\"><tr><th>Run</th>";
    for (Verdict verdict : present) out += "<th>" + std::string(result::to_string(verdict)) + "</th>";
    out += "<th>cases</th></tr>\n";
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        const auto& cases = page.runs[r].cases;
        out += "<tr data-run=\"" + escape(page.labels[r]) + "\"><th>" + escape(page.labels[r]) + "</th>";
        for (Verdict verdict : present) {
            const auto n = std::count_if(cases.begin(), cases.end(),
                                         [&](const CaseResult& c) { return c.verdict == verdict; });
            const std::string name(result::to_string(verdict));
            out += "<td data-verdict=\"" + name + "\" class=\"" +
                   (n > 0 ? "count " + verdict_class(verdict) : std::string("count zero")) + "\">" +
                   std::to_string(n) + "</td>";
        }
        out += "<td class=\"count\">" + std::to_string(cases.size()) + "</td></tr>\n";
    }
    return out + "</table>\n";
}

bool is_problem(Verdict verdict) {
    return verdict == Verdict::regressed || detail::verdict_is_bad(verdict);
}

const compare::Mismatch* first_failure(const CaseResult& case_result, std::string& batch) {
    for (const auto& b : case_result.batches) {
        for (const auto& mismatch : b.first_mismatches) {
            if (mismatch.severity == compare::Severity::failure) {
                batch = b.batch;
                return &mismatch;
            }
        }
    }
    return nullptr;
}

// The reason without its "first: …" tail when that mismatch is shown in full below it.
std::string reason_text(const std::string& reason, bool mismatch_shown) {
    const auto at = reason.find("; first: ");
    if (at == std::string::npos) return reason;
    return mismatch_shown || at + 9 == reason.size() ? reason.substr(0, at) : reason;
}

std::string problem_entry(const PageRuns& page, std::size_t r, const CaseResult& case_result) {
    std::string out = "<div class=\"problem " + verdict_class(case_result.verdict) + "-edge\" data-case=\"" +
                      escape(case_result.name) + "\" data-run=\"" + escape(page.labels[r]) + "\">";
    out += "<div class=\"head\">" + verdict_badge(case_result.verdict) + " <b>" + escape(case_result.name) +
           "</b>" +
           (page.side_by_side() ? " <span class=\"dim\">on " + escape(page.labels[r]) + "</span>" : "") +
           " <span class=\"dim\">" + escape(case_result.tier) + "</span></div>";
    std::string batch;
    const compare::Mismatch* mismatch = first_failure(case_result, batch);
    if (!case_result.reason.empty())
        out += "<div class=\"reason\" title=\"" + escape(case_result.reason) + "\">" +
               escape(reason_text(case_result.reason, mismatch != nullptr)) + "</div>";
    if (mismatch) {
        out += "<div class=\"mismatch\">First mismatch: <code>" +
               escape(detail::describe_mismatch(batch, *mismatch, false)) + "</code></div>";
        if (!mismatch->reproduce.empty())
            out +=
                "<div class=\"reproduce\">Reproduce: <code>" + escape(mismatch->reproduce) + "</code></div>";
    }
    if (!case_result.validation_messages.empty())
        out += "<div class=\"mismatch\">Validation: <code>" +
               escape(case_result.validation_messages.front()) + "</code></div>";
    const auto regressions = detail::change_lines(case_result, true);
    if (!regressions.empty()) {
        out += "<ul class=\"regressions\">";
        for (const auto& line : regressions) out += "<li>" + escape(line) + "</li>";
        out += "</ul>";
    }
    return out + "</div>\n";
}

std::string problems_part(const PageRuns& page) {
    std::vector<std::string> entries;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        for (const auto& case_result : page.runs[r].cases) {
            if (is_problem(case_result.verdict)) entries.push_back(problem_entry(page, r, case_result));
        }
    }
    std::string out =
        "<section id=\"problems\"><h2>Failed or regressed: " + std::to_string(entries.size()) + "</h2>\n";
    if (entries.empty()) return out + "<p class=\"good\">No case failed or regressed.</p></section>\n";
    for (std::size_t i = 0; i < entries.size() && i < problems_shown; ++i) out += entries[i];
    if (entries.size() > problems_shown) {
        out += "<details class=\"more\"><summary>" + std::to_string(entries.size() - problems_shown) +
               " more failed or regressed</summary>\n";
        for (std::size_t i = problems_shown; i < entries.size(); ++i) out += entries[i];
        out += "</details>\n";
    }
    return out + "</section>\n";
}

// Warned cases, and cases of schema 1 files that passed with warnings (that schema had no
// warned verdict and did not name the rules).
std::string warnings_part(const PageRuns& page) {
    std::string rows;
    std::size_t count = 0;
    bool unnamed = false;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        for (const auto& case_result : page.runs[r].cases) {
            const uint64_t warnings = warning_count(case_result);
            const bool shown =
                case_result.verdict == Verdict::warned || (warnings > 0 && !is_problem(case_result.verdict));
            if (!shown) continue;
            ++count;
            std::string rules;
            for (const auto& [rule, n] : result::warnings_by_rule(case_result))
                rules += (rules.empty() ? "" : ", ") + escape(rule) + " <b>" + std::to_string(n) + "</b>";
            if (rules.empty()) {
                rules = "<b>" + std::to_string(warnings) + "</b>*";
                unnamed = true;
            }
            rows += "<tr data-case=\"" + escape(case_result.name) + "\"><td>" + escape(case_result.name) +
                    "</td>" + (page.side_by_side() ? "<td>" + escape(page.labels[r]) + "</td>" : "") +
                    "<td>" + verdict_badge(case_result.verdict) + "</td><td>" + rules + "</td></tr>\n";
        }
    }
    std::string out = "<section id=\"warnings\"><h2>Warned: " + std::to_string(count) + "</h2>\n";
    if (count == 0) return out + "<p class=\"good\">No case warned.</p></section>\n";
    out += "<table class=\"warned\"><tr><th>Case</th>" +
           std::string(page.side_by_side() ? "<th>Run</th>" : "") +
           "<th>Verdict</th><th>Warnings by rule</th></tr>\n" + rows + "</table>\n";
    if (unnamed)
        out +=
            "<p class=\"dim\">* rules not recorded: results of schema 1, which had no warned verdict and "
            "counted "
            "warnings without naming their rules.</p>\n";
    return out + "</section>\n";
}

// Expected failures and skipped cases with their reasons: known, so folded away.
std::string known_part(const PageRuns& page) {
    std::string items;
    std::size_t count = 0;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        for (const auto& case_result : page.runs[r].cases) {
            if (case_result.verdict != Verdict::expected_failure && case_result.verdict != Verdict::skipped)
                continue;
            ++count;
            items +=
                "<li>" + verdict_badge(case_result.verdict) + " <b>" + escape(case_result.name) + "</b>" +
                (page.side_by_side() ? " <span class=\"dim\">on " + escape(page.labels[r]) + "</span>" : "") +
                ": " + escape(case_result.reason) + "</li>\n";
        }
    }
    if (count == 0) return {};
    return "<details class=\"known\"><summary>Expected failures and skipped cases: " + std::to_string(count) +
           "</summary><ul>" + items + "</ul></details>\n";
}

}  // namespace

std::string summary_section(const PageRuns& page) {
    std::string out = "<section id=\"runs\">" + identity_table(page) + counts_table(page) + "</section>\n";
    out += problems_part(page);
    out += warnings_part(page);
    out += known_part(page);
    return out;
}

}  // namespace asb::report::html
