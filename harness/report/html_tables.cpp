// report.html's long tables, each collapsed and filterable: every case's verdict by tier, the
// coverage matrix by kind of item, the work ledger by tier, and the changes against a baseline.
#include <algorithm>
#include <set>

#include "io/text_format.hpp"
#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

std::string run_headers(const PageRuns& page) {
    std::string out;
    for (const auto& label : page.labels) out += "<th>" + escape(label) + "</th>";
    return out;
}

// "12 passed, 1 failed" for the verdicts of some cases, worst first, coloured.
std::string verdict_summary(const std::vector<const CaseResult*>& cases) {
    std::string out;
    for (result::Verdict verdict : result::verdicts_worst_first()) {
        const auto n = std::count_if(cases.begin(), cases.end(),
                                     [&](const CaseResult* c) { return c->verdict == verdict; });
        if (n == 0) continue;
        out += (out.empty() ? "" : " ") + std::string("<span class=\"badge ") + verdict_class(verdict) +
               "\">" + std::to_string(n) + " " + std::string(result::to_string(verdict)) + "</span>";
    }
    return out.empty() ? std::string("<span class=\"dim\">-</span>") : out;
}

std::string ledger_cells(const CaseResult& c) {
    const auto& l = c.ledger;
    auto cell = [](const std::string& text) { return "<td class=\"num\">" + escape(text) + "</td>"; };
    std::string skipped;
    for (const auto& line : l.skipped) skipped += (skipped.empty() ? "" : "; ") + line;
    return cell(std::to_string(l.structures_built) + " / " + std::to_string(l.structures_reused)) +
           cell(std::to_string(l.shaders_compiled)) +
           cell(std::to_string(l.pipelines_created) + " / " + std::to_string(l.pipelines_reused)) +
           cell(io::format_bytes(l.bytes_allocated)) + cell(std::to_string(l.queries_issued)) +
           cell(std::to_string(l.reference_computed) + " / " + std::to_string(l.reference_cache_hits)) +
           cell(format_duration(l.pipeline_seconds)) + cell(format_duration(l.reference_seconds)) +
           cell(format_duration(c.wall_seconds)) + cell(format_duration(c.device_seconds)) +
           "<td class=\"skipped\">" + escape(skipped) + "</td>";
}

}  // namespace

std::string verdicts_table(const PageRuns& page) {
    LongTable table;
    table.id = "verdicts-table";
    table.css_class = "verdicts";
    table.columns = 2 + page.runs.size();
    table.head = "<tr><th>Case</th><th>Tier</th>" + run_headers(page) + "</tr>";
    for (const auto& [tier, case_names] : page.tiers) {
        TableGroup group{tier, {}};
        for (const auto& case_name : case_names) {
            std::string row = "<tr><td>" + escape(case_name) + "</td><td>" + escape(tier) + "</td>";
            for (const auto& run : page.runs) row += verdict_cell(find_case(run, case_name));
            group.rows.push_back(row + "</tr>");
        }
        table.groups.push_back(std::move(group));
    }
    table.summary = "All verdicts: " + std::to_string(page.case_names.size()) + " cases by tier";
    std::string out = "<section id=\"verdicts\"><h2>All verdicts</h2>\n";
    if (page.case_names.empty()) return out + "<p>No case ran.</p></section>\n";
    return out + long_table(table) + "</section>\n";
}

// Items (facts "covers:<kind>:<value>") grouped by kind; per run, the verdicts of the cases
// covering each item.
std::string coverage_table(const PageRuns& page) {
    // item -> case names
    std::map<std::string, std::set<std::string>> items;
    for (const auto& run : page.runs) {
        for (const auto& case_result : run.cases) {
            for (const auto& [key, value] : case_result.facts) {
                if (key.size() > 7 && starts_with(key, "covers:"))
                    items[key.substr(7)].insert(case_result.name);
            }
        }
    }
    std::string out = "<section id=\"coverage\"><h2>Coverage</h2>\n";
    if (items.empty())
        return out + "<p>No case declares what it covers (facts \"covers:&lt;item&gt;\").</p></section>\n";
    LongTable table;
    table.id = "coverage-table";
    table.css_class = "coverage";
    table.columns = 3 + page.runs.size();
    table.head = "<tr><th>Item</th><th>Cases</th>" + run_headers(page) + "<th>Covered by</th></tr>";
    std::map<std::string, TableGroup> by_kind;
    for (const auto& [item, case_names] : items) {
        const auto colon = item.find(':');
        const std::string kind = colon == std::string::npos ? std::string("other") : item.substr(0, colon);
        std::string row = "<tr><td>" + escape(item) + "</td><td class=\"num\">" +
                          std::to_string(case_names.size()) + "</td>";
        for (const auto& run : page.runs) {
            std::vector<const CaseResult*> cases;
            for (const auto& name : case_names)
                if (const CaseResult* found = find_case(run, name)) cases.push_back(found);
            row += "<td>" + verdict_summary(cases) + "</td>";
        }
        std::string names;
        for (const auto& name : case_names) names += (names.empty() ? "" : ", ") + escape(name);
        row += "<td><details><summary>" + std::to_string(case_names.size()) + " cases</summary>" + names +
               "</details></td></tr>";
        by_kind[kind].label = kind;
        by_kind[kind].rows.push_back(row);
    }
    for (auto& [kind, group] : by_kind) table.groups.push_back(std::move(group));
    table.summary = "Coverage matrix: " + std::to_string(items.size()) + " items by kind";
    return out + long_table(table) + "</section>\n";
}

std::string ledger_table(const PageRuns& page) {
    LongTable table;
    table.id = "ledger-table";
    table.css_class = "ledger";
    table.columns = 13;
    table.head =
        "<tr><th>Case</th><th>Run</th><th>Structures built / reused</th><th>Shaders</th><th>Pipelines "
        "created / reused</th><th>Allocated</th><th>Queries</th><th>Reference computed / cached</th>"
        "<th>Pipeline time</th><th>Reference time</th><th>Wall</th><th>Device</th><th>Not done</th></tr>";
    for (const auto& [tier, case_names] : page.tiers) {
        TableGroup group{tier, {}};
        for (const auto& case_name : case_names) {
            for (std::size_t r = 0; r < page.runs.size(); ++r) {
                const CaseResult* case_result = find_case(page.runs[r], case_name);
                if (!case_result) continue;
                group.rows.push_back("<tr><td>" + escape(case_name) + "</td><td>" + escape(page.labels[r]) +
                                     "</td>" + ledger_cells(*case_result) + "</tr>");
            }
        }
        table.groups.push_back(std::move(group));
    }
    std::string out = "<section id=\"ledger\"><h2>Work ledger</h2>\n";
    if (page.case_names.empty()) return out + "<p>No case ran.</p></section>\n";
    table.summary = "Work ledger: " + std::to_string(row_count(table)) + " rows by tier";
    return out + long_table(table) + "</section>\n";
}

// Each run's comparison with its baseline: the informative changes listed, the others counted
// by kind in one line (all of them are in results.json).
std::string changes_section(const PageRuns& page) {
    std::string out = "<section id=\"changes\"><h2>Changes against the baseline</h2>\n";
    LongTable table;
    table.id = "changes-table";
    table.css_class = "changes";
    table.columns = 4;
    table.head = "<tr><th>Case</th><th>Kind</th><th>Change</th><th>Regression</th></tr>";
    std::string counted;
    bool compared = false;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        const auto& baseline = page.runs[r].baseline;
        if (!baseline) continue;
        compared = true;
        TableGroup group{page.labels[r] + " against " + baseline->baseline_key, {}};
        std::map<std::string, std::size_t> uninformative;
        for (const auto& change : baseline->changes) {
            if (!change.informative) {
                ++uninformative[change.kind];
                continue;
            }
            group.rows.push_back(std::string("<tr") + (change.regression ? " class=\"regression\"" : "") +
                                 "><td>" + escape(change.case_name) + "</td><td>" + escape(change.kind) +
                                 "</td><td>" + escape(change.text) + "</td><td>" +
                                 (change.regression ? "yes" : "no") + "</td></tr>");
        }
        std::size_t total = 0;
        std::string kinds;
        for (const auto& [kind, n] : uninformative) {
            total += n;
            kinds += (kinds.empty() ? "" : ", ") + kind + " " + std::to_string(n);
        }
        if (total > 0)
            counted += "<p class=\"dim\">" + escape(page.labels[r]) + ": " + std::to_string(total) +
                       " uninformative change(s) not listed (" + escape(kinds) +
                       "); results.json has them.</p>\n";
        if (group.rows.empty())
            group.rows.push_back(
                "<tr><td colspan=\"4\">No informative change against the baseline.</td></tr>");
        table.groups.push_back(std::move(group));
    }
    if (!compared) return out + "<p>No baseline comparison was made.</p></section>\n";
    table.summary = "Changes: " + std::to_string(row_count(table)) + " rows";
    return out + counted + long_table(table) + "</section>\n";
}

}  // namespace asb::report::html
