// report.html's A/B section: for a run made by `asbench compare`, B's time over A's per case and
// metric from interleaved rounds, as a table (medians, ratio, interval, rounds, verdict) and as a
// plot of the ratios with their intervals, so a slowdown and how sure it is read at a glance.
#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

std::string verdict_text(const std::string& verdict) {
    if (verdict == "slower") return "<span class=\"badge v-regressed\">slower</span>";
    if (verdict == "faster") return "<span class=\"badge v-passed\">faster</span>";
    return escape(verdict);
}

std::string sides(const result::AbComparison& ab, const std::string& run_label) {
    return "<p>A: <b>" + escape(ab.a_label) + "</b> (" + escape(ab.a_device.name) + ", driver " +
           escape(ab.a_device.driver_version) + "; its results are in <code>a/results.json</code>). B: <b>" +
           escape(ab.b_label) + "</b> (" + escape(run_label) + "). " +
           escape(detail::format_double("%.3g", 100 * ab.confidence)) +
           "% intervals of B/A from interleaved rounds; a metric is slower or faster when its interval "
           "lies wholly beyond " +
           escape(detail::format_double("%.3g", 100 * ab.threshold)) + "%.</p>\n";
}

std::string ratio_plot(const result::AbComparison& ab, std::size_t run_index, Plots& plots) {
    Json labels = Json::array(), points = Json::array();
    for (const auto& m : ab.metrics) {
        const std::string label = m.case_name + " / " + m.metric;
        labels.push_back(label);
        points.push_back(Json{{"x", label},
                              {"y", plot_number(m.ratio)},
                              {"low", plot_number(m.ci_low)},
                              {"high", plot_number(m.ci_high)},
                              {"name", label + " (" + m.verdict + ")"}});
    }
    if (points.empty()) return {};
    Json y = axis_json("B / A (1 = same)", false);
    y["fit"] = true;  // the ratios sit near 1: the axis spans them, not 0..max
    Json spec{{"id", "plot-ab-" + std::to_string(run_index)},
              {"chart", "points"},
              {"title", "B / A per case and metric (ratio of medians, interval)"},
              {"x", axis_json("", false)},
              {"y", std::move(y)},
              {"labels", std::move(labels)},
              {"legend", false},
              {"datasets", Json::array({Json{{"label", "B / A"}, {"points", std::move(points)}}})}};
    return plots.add(std::move(spec), "ab", "tall") + "\n";
}

std::string ratio_table(const result::AbComparison& ab) {
    std::string out =
        "<table class=\"ab\"><thead><tr><th>Case</th><th>Metric</th><th>A median</th><th>B median</th>"
        "<th>B / A</th><th>Interval</th><th>Rounds</th><th>Verdict</th></tr></thead><tbody>\n";
    for (const auto& m : ab.metrics) {
        out += std::string("<tr") + (m.verdict == "slower" ? " class=\"regression\"" : "") + "><td>" +
               escape(m.case_name) + "</td><td>" + escape(m.metric) + "</td><td class=\"num\">" +
               escape(format_duration(m.a_median)) + "</td><td class=\"num\">" + escape(format_duration(m.b_median)) +
               "</td><td class=\"num\">" + escape(detail::format_double("%.4f", m.ratio)) + "</td><td class=\"num\">" +
               escape(detail::format_double("%.4f", m.ci_low)) + " \xE2\x80\x93 " +
               escape(detail::format_double("%.4f", m.ci_high)) + " <span class=\"dim\">" +
               escape(detail::format_double("%.4g", 100 * m.coverage)) + "%</span></td><td class=\"num\">" +
               std::to_string(m.rounds) + "</td><td>" + verdict_text(m.verdict) + "</td></tr>\n";
    }
    return out + "</tbody></table>\n";
}

}  // namespace

std::string ab_section(const PageRuns& page, Plots& plots) {
    std::string out;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        const auto& ab = page.runs[r].ab;
        if (!ab) continue;
        out += sides(*ab, page.labels[r]);
        if (ab->metrics.empty()) {
            out += "<p>No metric was timed by both sides.</p>\n";
            continue;
        }
        out += ratio_table(*ab) + ratio_plot(*ab, r, plots);
    }
    if (out.empty()) return {};
    return "<section id=\"ab\"><h2>A/B: B over A</h2>\n" + out + "</section>\n";
}

}  // namespace asb::report::html
