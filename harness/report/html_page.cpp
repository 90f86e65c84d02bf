// report.html: one self-contained offline page of one run or several side by side. The first
// screen answers what broke, what got slower and what warned; timings, plots and the long tables
// follow. Tables are plain HTML; every plot is a canvas that the page's own script fills with
// the inlined Chart.js from the data block.
#include <fstream>
#include <sstream>

#include "report/html_parts.hpp"
#include "report/report.hpp"

namespace asb::report {
namespace {

using html::Json;

std::optional<std::pair<std::filesystem::path, std::string>> load_chartjs(const HtmlOptions& options) {
    std::vector<std::filesystem::path> candidates;
    if (!options.chartjs_path.empty()) {
        candidates.push_back(options.chartjs_path);
    } else {
        candidates = default_chartjs_candidates();
    }
    for (const auto& candidate : candidates) {
        std::ifstream file(candidate, std::ios::binary);
        if (!file) continue;
        std::ostringstream content;
        content << file.rdbuf();
        if (!file.bad() && !content.str().empty()) return std::make_pair(candidate, content.str());
    }
    return std::nullopt;
}

Json runs_json(const html::PageRuns& page) {
    Json out = Json::array();
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        const auto& run = page.runs[r];
        std::map<std::string, std::string> verdicts;
        for (const auto& case_result : run.cases)
            verdicts[case_result.name] = std::string(result::to_string(case_result.verdict));
        out.push_back(Json{{"label", page.labels[r]},
                           {"run_id", run.run_id},
                           {"device", run.device.name},
                           {"driver", run.device.driver_name + " " + run.device.driver_version},
                           {"baseline_key", run.device.baseline_key},
                           {"complete", run.complete},
                           {"verdicts", verdicts}});
    }
    return out;
}

std::string page_title(const html::PageRuns& page) {
    if (page.runs.size() == 1) return "asbench report: " + page.runs.front().run_id;
    std::string title = "asbench report:";
    for (std::size_t r = 0; r < page.labels.size(); ++r) title += (r == 0 ? " " : " vs ") + page.labels[r];
    return title;
}

std::string banners(const html::PageRuns& page, bool chartjs_found) {
    std::string out;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        if (page.runs[r].complete) continue;
        out +=
            "<p class=\"banner\" data-incomplete=\"true\">INCOMPLETE RUN: " + html::escape(page.labels[r]) +
            " was interrupted; only " + std::to_string(page.runs[r].cases.size()) +
            " case(s) finished.</p>\n";
    }
    if (page.runs.empty()) out += "<p>No run to show.</p>\n";
    if (!chartjs_found) {
        out +=
            "<p class=\"notice\" id=\"chartjs-missing\">The plots need Chart.js, which was not found: "
            "install "
            "Debian's package libjs-chart.js (or give its file to the report) and write the report again. "
            "The "
            "tables are complete without it.</p>\n";
    }
    return out;
}

struct Section {
    std::string id, title, html;
};

std::string navigation(const std::vector<Section>& sections) {
    std::string out = "<nav>";
    for (const auto& section : sections) {
        if (!section.html.empty() && !section.title.empty())
            out += "<a href=\"#" + section.id + "\">" + html::escape(section.title) + "</a>";
    }
    return out + "</nav>\n";
}

}  // namespace

std::vector<std::filesystem::path> default_chartjs_candidates() {
    const std::filesystem::path folder = "/usr/share/javascript/chart.js";
    return {folder / "chart.umd.min.js", folder / "chart.umd.js", folder / "chart.min.js",
            folder / "Chart.min.js", folder / "chart.js"};
}

std::string report_html(const std::vector<result::RunResult>& runs, const HtmlOptions& options) {
    const html::PageRuns page(runs);
    const auto chartjs = load_chartjs(options);
    html::Plots plots;

    // In the order read: the first screen, then how fast, then the curves, then the long tables.
    const std::vector<Section> sections = {
        {"runs", "", html::summary_section(page)},
        {"ab", "A/B", html::ab_section(page, plots)},
        {"timings", "Timings", html::timings_section(page, plots)},
        {"stress", "Stress series", html::stress_section(page, plots)},
        {"sizes", "Compaction and sizes", html::sizes_section(page)},
        {"verdicts", "All verdicts", html::verdicts_table(page)},
        {"coverage", "Coverage", html::coverage_table(page)},
        {"ledger", "Ledger", html::ledger_table(page)},
        {"changes", "Changes against the baseline", html::changes_section(page)},
    };
    const Json data{{"schema", "asbench-report-data-2"},
                    {"runs", runs_json(page)},
                    {"plots", plots.specs()},
                    {"chartjs", chartjs ? Json(chartjs->first.string()) : Json(nullptr)}};

    const std::string title = page_title(page);
    std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                      html::escape(title) + "</title>\n<style>" + html::page_style + "</style>\n";
    // The page's state is also mirrored onto <html> (data-asbench-errors, data-asbench-rendered,
    // data-asbench-chartjs, data-asbench-done), where a DOM dump shows it.
    out +=
        "<script>window.asbenchErrors = []; window.addEventListener('error', function (e) { "
        "window.asbenchErrors.push(String(e.message)); document.documentElement.setAttribute("
        "'data-asbench-errors', JSON.stringify(window.asbenchErrors)); });</script>\n";
    if (chartjs) out += "<script>\n" + html::script_safe(chartjs->second) + "\n</script>\n";
    out += "</head>\n<body>\n<h1>" + html::escape(title) + "</h1>\n";
    out += banners(page, chartjs.has_value());
    out += navigation(sections);
    for (const auto& section : sections) out += section.html;
    out += "<script type=\"application/json\" id=\"asbench-data\">" + html::json_for_script(data) +
           "</script>\n";
    out += std::string("<script>") + html::error_bar_script + "</script>\n<script>" + html::page_script +
           "</script>\n<script>" + html::filter_script + "</script>\n</body>\n</html>\n";
    return out;
}

}  // namespace asb::report
