// report.html's stress series: stress cases are one point each of a series (metrics
// "stress:<series>/<statistic>:<x>", runner/step_conclude.cpp). Grouped back into series, each
// statistic is one chart with a curve per run over x; series of one point are a table.
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

struct StressValue {
    double x = 0, y = 0;
    std::string case_name;
};

// series -> statistic -> run -> points
using Curves = std::map<std::string, std::map<std::string, std::vector<std::vector<StressValue>>>>;

// The order a reader scans them in: the errors, then the counts.
const std::vector<std::pair<std::string, std::string>>& statistic_names() {
    static const std::vector<std::pair<std::string, std::string>> names = {
        {"precision_t_max_ulps", "precision class: t error, max (ulps), against the threshold"},
        {"precision_warnings", "precision warnings (R2.4, over the series' thresholds)"},
        {"precision_barycentrics_max_ulps", "precision class: barycentric error, max (ulps of 1)"},
        {"precision_object_ray_max_ulps", "precision class: object ray error, max (ulps)"},
        {"precision_matrices_max_ulps", "precision class: matrix error, max (ulps)"},
        {"t_error_max_ulps", "t error, max (ulps)"},
        {"t_error_p99_ulps", "t error, 99th percentile (ulps)"},
        {"barycentric_error_max", "barycentric error, max (absolute)"},
        {"miss_rate", "miss rate (misses / rays that must hit)"},
        {"watertight_violations", "watertightness violations"},
        {"failures", "failures"},
    };
    return names;
}

int statistic_rank(const std::string& statistic) {
    const auto& names = statistic_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i].first == statistic) return static_cast<int>(i);
    return static_cast<int>(names.size());
}

std::string statistic_label(const std::string& statistic) {
    for (const auto& [name, label] : statistic_names())
        if (name == statistic) return label;
    return statistic;
}

std::vector<std::string> sorted_statistics(
    const std::map<std::string, std::vector<std::vector<StressValue>>>& by) {
    std::vector<std::string> out;
    for (const auto& [statistic, runs] : by) out.push_back(statistic);
    std::stable_sort(out.begin(), out.end(),
                     [](const auto& a, const auto& b) { return statistic_rank(a) < statistic_rank(b); });
    return out;
}

Curves collect(const PageRuns& page) {
    Curves curves;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        for (const auto& case_result : page.runs[r].cases) {
            for (const auto& [key, value] : case_result.metrics) {
                if (!starts_with(key, "stress:")) continue;
                const std::string rest = key.substr(7);
                const auto colon = rest.rfind(':');
                if (colon == std::string::npos || colon == 0) continue;
                const auto x = parse_number(rest.substr(colon + 1));
                if (!x) continue;
                const std::string name = rest.substr(0, colon);
                const auto slash = name.rfind('/');
                // Keys without a statistic ("stress:<series>:<x>") came before statistics were named.
                const std::string series = slash == std::string::npos ? name : name.substr(0, slash);
                const std::string statistic = slash == std::string::npos ? "value" : name.substr(slash + 1);
                if (statistic.find('@') != std::string::npos) continue;  // per API: api_table
                auto& per_run = curves[series][statistic];
                per_run.resize(page.runs.size());
                per_run[r].push_back({*x, value, case_result.name});
            }
        }
    }
    for (auto& [series, statistics] : curves) {
        for (auto& [statistic, per_run] : statistics) {
            for (auto& points : per_run) {
                std::sort(points.begin(), points.end(),
                          [](const StressValue& a, const StressValue& b) { return a.x < b.x; });
            }
        }
    }
    return curves;
}

std::vector<double> xs_of(const std::map<std::string, std::vector<std::vector<StressValue>>>& statistics) {
    std::set<double> xs;
    for (const auto& [statistic, per_run] : statistics)
        for (const auto& points : per_run)
            for (const auto& point : points) xs.insert(point.x);
    return {xs.begin(), xs.end()};
}

bool all_zero(const std::vector<std::vector<StressValue>>& per_run) {
    for (const auto& points : per_run)
        for (const auto& point : points)
            if (point.y != 0) return false;
    return true;
}

// x on a log axis where the series spans two decades or more.
bool log_x(const std::vector<double>& xs) {
    return !xs.empty() && xs.front() > 0 && xs.back() / xs.front() >= 100;
}

// "precision_<class>_max_ulps" -> "precision_<class>_threshold_ulps" (drawn in its chart, not alone).
std::string threshold_of(const std::string& statistic) {
    const std::string suffix = "_max_ulps";
    if (!starts_with(statistic, "precision_") || statistic.size() <= suffix.size() ||
        statistic.compare(statistic.size() - suffix.size(), suffix.size(), suffix) != 0)
        return {};
    return statistic.substr(0, statistic.size() - suffix.size()) + "_threshold_ulps";
}

bool is_threshold(const std::string& statistic) {
    const std::string suffix = "_threshold_ulps";
    return starts_with(statistic, "precision_") && statistic.size() > suffix.size() &&
           statistic.compare(statistic.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string chart(const PageRuns& page, const std::string& series, const std::string& statistic,
                  const std::vector<std::vector<StressValue>>& per_run, bool log, Plots& plots,
                  const std::vector<std::vector<StressValue>>* threshold = nullptr) {
    Json datasets = Json::array();
    if (threshold != nullptr && !threshold->empty()) {  // the first run's thresholds: the case's own
        Json data = Json::array();
        for (const auto& point : threshold->front())
            if (std::isfinite(point.y) && !(log && point.x <= 0))
                data.push_back(Json{{"x", point.x}, {"y", point.y}, {"name", point.case_name}});
        datasets.push_back(Json{{"label", "threshold"}, {"points", std::move(data)}});
    }
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        Json data = Json::array();
        if (r < per_run.size()) {
            for (const auto& point : per_run[r]) {
                if (!std::isfinite(point.y) || (log && point.x <= 0)) continue;
                data.push_back(Json{{"x", point.x}, {"y", point.y}, {"name", point.case_name}});
            }
        }
        datasets.push_back(Json{{"label", page.labels[r]}, {"points", std::move(data)}});
    }
    Json spec{{"id", "plot-stress-" + id_part(series) + "-" + id_part(statistic)},
              {"chart", "scatter"},
              {"line", true},
              {"title", statistic_label(statistic)},
              {"x", axis_json(series + " (x)", log)},
              {"y", axis_json("", false)},
              {"legend", page.side_by_side() || threshold != nullptr},
              {"datasets", std::move(datasets)}};
    return plots.add(std::move(spec), "stress", "small",
                     " data-series=\"" + escape(series) + "\" data-statistic=\"" + escape(statistic) + "\"");
}

std::string format_x(double x) {
    return detail::format_double("%.6g", x);
}

std::string series_block(const PageRuns& page, const std::string& series,
                         const std::map<std::string, std::vector<std::vector<StressValue>>>& statistics,
                         Plots& plots) {
    const auto xs = xs_of(statistics);
    const bool log = log_x(xs);
    std::string charts, zero;
    for (const auto& statistic : sorted_statistics(statistics)) {
        if (is_threshold(statistic)) continue;
        const auto& per_run = statistics.at(statistic);
        const auto threshold = statistics.find(threshold_of(statistic));
        if (all_zero(per_run)) {
            zero += (zero.empty() ? "" : ", ") + statistic_label(statistic);
        } else {
            charts += chart(page, series, statistic, per_run, log, plots,
                            threshold == statistics.end() ? nullptr : &threshold->second);
        }
    }
    std::string out = "<div class=\"series\" id=\"stress-" + escape(id_part(series)) + "\"><h3>" +
                      escape(series) + " <span class=\"dim\">" + std::to_string(xs.size()) +
                      " points, x from " + escape(format_x(xs.front())) + " to " +
                      escape(format_x(xs.back())) + (log ? " (log axis)" : "") + "</span></h3>\n";
    if (!zero.empty())
        out += "<p class=\"dim\">Zero at every point on every run: " + escape(zero) + ".</p>\n";
    if (!charts.empty()) out += "<div class=\"grid\">" + charts + "</div>\n";
    return out + "</div>\n";
}

// Series of a single x: nothing to draw a curve through; their non-zero statistics per run.
std::string single_point_table(const PageRuns& page, const Curves& curves) {
    LongTable table;
    table.id = "stress-single-table";
    table.css_class = "stress-single";
    table.columns = 3 + page.runs.size();
    table.head = "<tr><th>Series</th><th>x</th><th>Case</th>";
    for (const auto& label : page.labels) table.head += "<th>" + escape(label) + "</th>";
    table.head += "</tr>";
    TableGroup group;
    for (const auto& [series, statistics] : curves) {
        const auto xs = xs_of(statistics);
        if (xs.size() != 1) continue;
        std::string case_name, cells;
        for (std::size_t r = 0; r < page.runs.size(); ++r) {
            std::string text;
            for (const auto& statistic : sorted_statistics(statistics)) {
                const auto& per_run = statistics.at(statistic);
                if (r >= per_run.size() || per_run[r].empty()) continue;
                case_name = per_run[r].front().case_name;
                if (per_run[r].front().y != 0)
                    text += (text.empty() ? "" : "<br>") + escape(statistic) + " " +
                            escape(detail::format_double("%.4g", per_run[r].front().y));
            }
            cells +=
                "<td>" + (text.empty() ? std::string("<span class=\"dim\">all zero</span>") : text) + "</td>";
        }
        group.rows.push_back("<tr><td>" + escape(series) + "</td><td>" + escape(format_x(xs.front())) +
                             "</td><td>" + escape(case_name) + "</td>" + cells + "</tr>");
    }
    if (group.rows.empty()) return {};
    table.groups.push_back(std::move(group));
    table.summary = "Series of one point: " + std::to_string(row_count(table));
    return long_table(table);
}

// Per-API statistics ("stress:<series>/<statistic>@<api>:<x>"), one row per stress case, the APIs
// side by side: each cell the violation counts and errors of one API in one run.
std::string api_table(const PageRuns& page) {
    // (series, x, case) -> run -> api -> statistic -> value
    using Cells = std::map<std::string, std::map<std::string, double>>;
    std::map<std::tuple<std::string, double, std::string>, std::map<std::size_t, Cells>> rows;
    std::set<std::string> apis;
    for (std::size_t r = 0; r < page.runs.size(); ++r)
        for (const auto& case_result : page.runs[r].cases)
            for (const auto& [key, value] : case_result.metrics) {
                if (!starts_with(key, "stress:")) continue;
                const std::string rest = key.substr(7);
                const auto colon = rest.rfind(':'), slash = rest.rfind('/', colon), at = rest.rfind('@', colon);
                if (colon == std::string::npos || slash == std::string::npos || at == std::string::npos || at < slash)
                    continue;
                const auto x = parse_number(rest.substr(colon + 1));
                if (!x) continue;
                const std::string api = rest.substr(at + 1, colon - at - 1);
                apis.insert(api);
                rows[{rest.substr(0, slash), *x, case_result.name}][r][api][rest.substr(slash + 1, at - slash - 1)] = value;
            }
    if (rows.empty()) return {};
    std::vector<std::string> order(apis.begin(), apis.end());
    std::stable_partition(order.begin(), order.end(), [](const std::string& a) { return a == "pipeline"; });
    LongTable table;
    table.id = "stress-api-table";
    table.css_class = "stress-api";
    table.columns = 3 + page.runs.size() * order.size();
    table.head = "<tr><th>Series</th><th>x</th><th>Case</th>";
    for (const auto& label : page.labels)
        for (const auto& api : order)
            table.head += "<th>" + escape(page.runs.size() > 1 ? label + ": " + api : api) + "</th>";
    table.head += "</tr>";
    TableGroup group;
    for (const auto& [row, per_run] : rows) {
        std::string cells;
        for (std::size_t r = 0; r < page.runs.size(); ++r)
            for (const auto& api : order) {
                const auto run = per_run.find(r);
                const auto cell = run == per_run.end() ? nullptr : &run->second;
                if (!cell || !cell->count(api)) {
                    cells += "<td class=\"dim\">not traced</td>";
                    continue;
                }
                const auto& v = cell->at(api);
                auto get = [&](const char* s) { auto it = v.find(s); return it == v.end() ? 0.0 : it->second; };
                cells += "<td>failures " + escape(detail::format_double("%.4g", get("failures"))) +
                         "<br>watertight " + escape(detail::format_double("%.4g", get("watertight_violations"))) +
                         "<br>t max " + escape(detail::format_double("%.4g", get("t_error_max_ulps"))) +
                         " ulps<br>bary max " + escape(detail::format_double("%.4g", get("barycentric_error_max"))) +
                         "</td>";
            }
        group.rows.push_back("<tr><td>" + escape(std::get<0>(row)) + "</td><td>" + escape(format_x(std::get<1>(row))) +
                             "</td><td>" + escape(std::get<2>(row)) + "</td>" + cells + "</tr>");
    }
    table.groups.push_back(std::move(group));
    table.summary = "Stress cases traced through several APIs, side by side: " + std::to_string(row_count(table));
    return "<h3>Per API</h3>\n" + long_table(table);
}

}  // namespace

std::string stress_section(const PageRuns& page, Plots& plots) {
    const Curves curves = collect(page);
    if (curves.empty()) return {};
    std::string out =
        "<section id=\"stress\"><h2>Stress series</h2>\n<p class=\"dim\">Each stress case is one "
        "point of a series; a chart per statistic, a curve per run.</p>\n";
    for (const auto& [series, statistics] : curves) {
        if (xs_of(statistics).size() > 1) out += series_block(page, series, statistics, plots);
    }
    out += single_point_table(page, curves);
    out += api_table(page);
    return out + "</section>\n";
}

}  // namespace asb::report::html
