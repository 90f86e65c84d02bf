// report.html's timings: a table of every timing that has an interval (median, interval,
// repetitions, method, derived rates; side by side, the ratio between runs), and the timing plots,
// each point with its interval drawn as an error bar.
#include <algorithm>
#include <cmath>
#include <set>

#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

using measure::TimingStats;

constexpr std::size_t cells_per_run = 4;  // median, interval, samples, derived; then one Method column

// A timing has an interval when it was repeated; one sample is a single measurement.
bool has_interval(const TimingStats& stats) {
    return stats.samples.size() > 1;
}

const TimingStats* find_timing(const CaseResult* case_result, const std::string& key) {
    if (!case_result) return nullptr;
    const auto found = case_result->timings.find(key);
    return found == case_result->timings.end() || !has_interval(found->second) ? nullptr : &found->second;
}

std::string method_text(const measure::TimingMethod& method) {
    std::string text = method.kind;
    if (method.kind == "steady") {
        text += ", " + std::to_string(method.repetitions_per_submission) + " per submission \xC3\x97 " +
                std::to_string(method.submissions);
    } else if (method.kind == "isolated") {
        text += ", idle " + format_duration(method.idle_seconds) + " before each";
    }
    if (method.warmup_repetitions > 0 || method.warmup_submissions > 0) {
        text += "; warm-up " + std::to_string(method.warmup_repetitions) + " rep.";
        if (method.warmup_seconds > 0) text += " (" + format_duration(method.warmup_seconds) + ")";
        if (method.settled) text += ", settled";
    }
    return text;
}

// A rate or ratio derived from a timing: the case's metrics that belong to the timed thing.
struct Derived {
    std::string unit;
    double value = 0;
    bool ratio = false;  // a plain number, not a rate with an SI prefix
};

std::vector<double> metric_values(const CaseResult& case_result, const std::string& exact,
                                  const std::string& prefix) {
    std::vector<double> values;
    for (const auto& [key, value] : case_result.metrics) {
        if (key == exact || (!prefix.empty() && starts_with(key, prefix) && key.size() > prefix.size()))
            values.push_back(value);
    }
    return values;
}

std::vector<Derived> derived_of(const CaseResult& case_result, const std::string& key) {
    std::vector<Derived> out;
    auto add = [&](const std::string& unit, const std::string& exact, const std::string& prefix = {},
                   bool ratio = false) {
        const auto values = metric_values(case_result, exact, prefix);
        if (!values.empty()) out.push_back({unit, median_of(values), ratio});
    };
    const auto colon = key.find(':');
    const std::string kind = key.substr(0, colon);
    const std::string name = colon == std::string::npos ? std::string() : key.substr(colon + 1);
    if (kind == "blas_build" && !name.empty()) {
        add("triangles/s", "blas_build_triangles_per_second:" + name);
        add("B/primitive", "bytes_per_primitive:" + name, {}, true);
        add("compaction ratio", "compaction_ratio:" + name, {}, true);
        add("update/rebuild", "update_over_rebuild:" + name, "update_over_rebuild:" + name + "#", true);
    } else if (kind == "tlas_build") {
        add("instances/s", "tlas_build_instances_per_second");
        add("B/primitive", "bytes_per_primitive:tlas", {}, true);
    } else if (kind == "trace") {
        add("rays/s", "trace_rays_per_second:" + name);
    } else if (kind == "reference") {
        add("rays/s (CPU reference)", "reference_rays_per_second:" + name);
    } else if (kind == "blas_build_batched") {
        add("\xC3\x97 one call each (speed-up)", "batched_build_speedup", {}, true);
    }
    return out;
}

std::string format_value(const Derived& d, double value) {
    return d.ratio ? detail::format_double("%.4g", value) : detail::format_si(value);
}

std::string format_derived(const Derived& d) {
    return format_value(d, d.value) + " " + d.unit;
}

std::string derived_text(const std::vector<Derived>& derived) {
    std::string out;
    for (const auto& d : derived) out += (out.empty() ? "" : "<br>") + escape(format_derived(d));
    return out;
}

std::string interval_text(const TimingStats& stats) {
    return escape(format_duration_range(stats.ci_low, stats.ci_high)) + " <span class=\"dim\">\xC2\xB1" +
           escape(detail::format_double("%.2g", stats.relative_error * 100)) + "%</span>";
}

std::string timing_cells(const CaseResult& case_result, const std::string& key, const TimingStats& stats) {
    return "<td class=\"num\">" + escape(format_duration(stats.median)) + "</td><td class=\"num\">" +
           interval_text(stats) + "</td><td class=\"num\">" + std::to_string(stats.samples.size()) +
           "</td><td class=\"derived\">" + derived_text(derived_of(case_result, key)) + "</td>";
}

// One method for all runs when they agree (as they mostly do), else one line per run.
std::string method_cell(const PageRuns& page, const std::vector<std::set<std::string>>& methods) {
    std::set<std::string> all;
    for (const auto& run_methods : methods) all.insert(run_methods.begin(), run_methods.end());
    if (all.empty()) return "<td class=\"absent\">-</td>";
    auto joined = [](const std::set<std::string>& texts) {
        return texts.size() == 1 ? *texts.begin() : std::string("mixed");
    };
    if (all.size() == 1) return "<td class=\"method\">" + escape(*all.begin()) + "</td>";
    std::string out;
    for (std::size_t r = 0; r < methods.size(); ++r) {
        if (methods[r].empty()) continue;
        out += (out.empty() ? "" : "<br>") + escape(page.labels[r]) + ": " + escape(joined(methods[r]));
    }
    return "<td class=\"method\">" + out + "</td>";
}

std::string absent_cells() {
    return "<td class=\"absent\" colspan=\"" + std::to_string(cells_per_run) + "\">-</td>";
}

std::string ratio_cells(const std::vector<std::optional<double>>& medians) {
    std::string out;
    for (std::size_t r = 1; r < medians.size(); ++r) {
        if (medians[0] && medians[r] && *medians[0] > 0) {
            out += "<td class=\"num ratio\">" + detail::format_double("%.3g", *medians[r] / *medians[0]) +
                   "</td>";
        } else {
            out += "<td class=\"absent\">-</td>";
        }
    }
    return out;
}

std::string single_row(const PageRuns& page, const std::string& case_name, const std::string& key) {
    std::string cells;
    std::vector<std::optional<double>> medians;
    std::vector<std::set<std::string>> methods;
    for (const auto& run : page.runs) {
        const CaseResult* case_result = find_case(run, case_name);
        const TimingStats* stats = find_timing(case_result, key);
        cells += stats ? timing_cells(*case_result, key, *stats) : absent_cells();
        medians.push_back(stats ? std::optional<double>(stats->median) : std::nullopt);
        methods.push_back(stats ? std::set<std::string>{method_text(stats->method)}
                                : std::set<std::string>{});
    }
    return "<tr data-timing=\"" + escape(key) + "\"><td>" + escape(key) + "</td>" + cells +
           method_cell(page, methods) + ratio_cells(medians) + "</tr>";
}

// Medians, repetitions and derived values of a many-part family on one run, as ranges.
std::string family_cells(const CaseResult* case_result, const std::vector<std::string>& keys,
                         std::optional<double>& median, std::set<std::string>& methods) {
    std::vector<double> medians;
    std::size_t fewest = SIZE_MAX, most = 0;
    std::map<std::string, std::pair<Derived, std::vector<double>>> derived;  // by unit
    for (const auto& key : keys) {
        const TimingStats* stats = find_timing(case_result, key);
        if (!stats) continue;
        medians.push_back(stats->median);
        fewest = std::min(fewest, stats->samples.size());
        most = std::max(most, stats->samples.size());
        methods.insert(method_text(stats->method));
        for (const auto& d : derived_of(*case_result, key)) {
            derived[d.unit].first = d;
            derived[d.unit].second.push_back(d.value);
        }
    }
    if (medians.empty()) return absent_cells();
    median = median_of(medians);
    const auto [low, high] = std::minmax_element(medians.begin(), medians.end());
    std::string derived_html;
    for (auto& [unit, entry] : derived) {
        auto& [d, values] = entry;
        const auto [dl, dh] = std::minmax_element(values.begin(), values.end());
        d.value = median_of(values);
        derived_html += (derived_html.empty() ? "" : "<br>") + escape(format_derived(d));
        if (*dl != *dh)
            derived_html += " <span class=\"dim\">(" + escape(format_value(d, *dl)) + " \xE2\x80\x93 " +
                            escape(format_value(d, *dh)) + ")</span>";
    }
    return "<td class=\"num\">" + escape(format_duration(*median)) + " <span class=\"dim\">median of " +
           std::to_string(medians.size()) +
           "</span></td><td class=\"num\"><span class=\"dim\">medians</span> " +
           escape(format_duration_range(*low, *high)) + "</td><td class=\"num\">" + std::to_string(fewest) +
           (most > fewest ? "\xE2\x80\x93" + std::to_string(most) : "") + "</td><td class=\"derived\">" +
           derived_html + "</td>";
}

std::vector<std::string> family_rows(const PageRuns& page, const std::string& case_name, const Family& family,
                                     std::size_t columns) {
    std::string cells;
    std::vector<std::optional<double>> medians;
    std::vector<std::set<std::string>> methods(page.runs.size());
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        std::optional<double> median;
        cells += family_cells(find_case(page.runs[r], case_name), family.members, median, methods[r]);
        medians.push_back(median);
    }
    std::vector<std::string> rows;
    rows.push_back("<tr class=\"family\" data-timing=\"" + escape(family.label) + "\"><td>" +
                   escape(family.label) + " <span class=\"dim\">(" + std::to_string(family.members.size()) +
                   ")</span></td>" + cells + method_cell(page, methods) + ratio_cells(medians) + "</tr>");
    std::string parts;
    for (const auto& key : family.members) parts += single_row(page, case_name, key);
    rows.push_back("<tr class=\"parts\"><td colspan=\"" + std::to_string(columns) + "\"><details><summary>" +
                   std::to_string(family.members.size()) +
                   " timings, one per part</summary><table class=\"parts\">" + parts +
                   "</table></details></td></tr>");
    return rows;
}

std::string timings_head(const PageRuns& page) {
    const std::size_t ratios = page.runs.size() - 1;
    std::string out = "<tr><th rowspan=\"2\">Timing</th>";
    for (const auto& label : page.labels)
        out += "<th colspan=\"" + std::to_string(cells_per_run) + "\">" + escape(label) + "</th>";
    out += "<th rowspan=\"2\">Method</th>";
    for (std::size_t r = 1; r <= ratios; ++r)
        out += "<th rowspan=\"2\" title=\"median of " + escape(page.labels[r]) + " / median of " +
               escape(page.labels[0]) + "\">Ratio " + std::to_string(r + 1) + " / 1</th>";
    out += "</tr><tr>";
    for (std::size_t r = 0; r < page.runs.size(); ++r)
        out += "<th>Median</th><th>95% interval</th><th>Samples</th><th>Derived</th>";
    return out + "</tr>";
}

std::string timings_table(const PageRuns& page, std::size_t& singles) {
    LongTable table;
    table.id = "timings-table";
    table.css_class = "timings";
    table.head = timings_head(page);
    table.columns = 1 + cells_per_run * page.runs.size() + 1 + (page.runs.size() - 1);
    table.open = true;
    for (const auto& case_name : page.case_names) {
        std::set<std::string> key_set;
        for (const auto& run : page.runs) {
            const CaseResult* case_result = find_case(run, case_name);
            if (!case_result) continue;
            for (const auto& [key, stats] : case_result->timings) {
                if (has_interval(stats)) {
                    key_set.insert(key);
                } else {
                    ++singles;
                }
            }
        }
        if (key_set.empty()) continue;
        TableGroup group{case_name + " (" + tier_of(page, case_name) + ")", {}};
        for (const auto& family : families({key_set.begin(), key_set.end()})) {
            if (family.many()) {
                for (auto& row : family_rows(page, case_name, family, table.columns))
                    group.rows.push_back(row);
            } else {
                group.rows.push_back(single_row(page, case_name, family.members.front()));
            }
        }
        table.groups.push_back(std::move(group));
    }
    if (table.groups.empty()) return {};
    table.summary = "Timings with an interval: " + std::to_string(row_count(table)) + " rows in " +
                    std::to_string(table.groups.size()) + " cases";
    return long_table(table);
}

std::optional<uint64_t> primitives_of(const CaseResult& case_result, const std::string& key) {
    std::string structure;
    if (key == "tlas_build") {
        structure = "tlas";
    } else if (starts_with(key, "blas_build:")) {
        structure = key.substr(11);
    } else {
        return std::nullopt;
    }
    for (const auto& build : case_result.builds) {
        if (build.structure == structure &&
            (build.operation == "build" || build.operation == "batched_build"))
            return build.primitive_count;
    }
    return std::nullopt;
}

Json interval_point(double x, double y, double low, double high, const std::string& name) {
    return Json{{"x", x}, {"y", y}, {"low", plot_number(low)}, {"high", plot_number(high)}, {"name", name}};
}

// Build time (median, interval) against the structure's primitive count, log-log.
std::string build_time_plot(const PageRuns& page, Plots& plots) {
    Json datasets = Json::array();
    std::size_t points = 0;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        Json data = Json::array();
        for (const auto& case_result : page.runs[r].cases) {
            for (const auto& [key, stats] : case_result.timings) {
                const auto primitives = primitives_of(case_result, key);
                if (!has_interval(stats) || !primitives || *primitives == 0 || !(stats.median > 0)) continue;
                data.push_back(interval_point(static_cast<double>(*primitives), stats.median, stats.ci_low,
                                              stats.ci_high, case_result.name + " / " + key));
            }
        }
        points += data.size();
        datasets.push_back(Json{{"label", page.labels[r]}, {"points", std::move(data)}});
    }
    if (points == 0) return {};
    Json spec{{"id", "plot-build-time"},
              {"chart", "scatter"},
              {"line", false},
              {"title", "Build time (median, 95% interval) against primitives"},
              {"x", axis_json("primitives (triangles, boxes or instances)", true)},
              {"y", axis_json("seconds", true)},
              {"datasets", std::move(datasets)}};
    return "<h3>Build time against primitive count</h3>\n" +
           plots.add(std::move(spec), "build-time", "wide", " data-timing-plot=\"true\"") + "\n";
}

// Rays per second of each traced batch, bars with the interval the timing's interval gives.
std::string trace_rate_plot(const PageRuns& page, Plots& plots) {
    std::vector<std::string> labels;
    std::vector<std::map<std::string, Json>> per_run(page.runs.size());
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        for (const auto& case_result : page.runs[r].cases) {
            for (const auto& [key, stats] : case_result.timings) {
                if (!starts_with(key, "trace:") || !has_interval(stats)) continue;
                const auto rate = case_result.metrics.find("trace_rays_per_second:" + key.substr(6));
                if (rate == case_result.metrics.end() || !(rate->second > 0) || !(stats.median > 0)) continue;
                const std::string label = case_result.name + " / " + key.substr(6);
                if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
                // rays / time: the slowest time of the interval gives the lowest rate.
                const double rays_seconds = rate->second * stats.median;
                Json point = interval_point(0, rate->second, rays_seconds / stats.ci_high,
                                            stats.ci_low > 0 ? rays_seconds / stats.ci_low : NAN, label);
                point["x"] = label;
                per_run[r][label] = std::move(point);
            }
        }
    }
    if (labels.empty()) return {};
    std::sort(labels.begin(), labels.end());
    Json datasets = Json::array();
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        Json data = Json::array();
        for (const auto& label : labels) {
            const auto found = per_run[r].find(label);
            if (found != per_run[r].end()) data.push_back(found->second);
        }
        datasets.push_back(Json{{"label", page.labels[r]}, {"points", std::move(data)}});
    }
    Json spec{{"id", "plot-trace-rate"},
              {"chart", "bar"},
              {"title", "Rays per second (median, 95% interval) per case / batch"},
              {"x", axis_json("", false)},
              {"y", axis_json("rays per second", true)},
              {"labels", labels},
              {"datasets", std::move(datasets)}};
    return "<h3>Trace rate per case</h3>\n" +
           plots.add(std::move(spec), "trace-rate", "tall", " data-timing-plot=\"true\"") + "\n";
}

}  // namespace

std::string timings_section(const PageRuns& page, Plots& plots) {
    std::string out = "<section id=\"timings\"><h2>Timings</h2>\n";
    std::size_t singles = 0;
    const std::string table = timings_table(page, singles);
    if (table.empty()) {
        out += "<p>No timing was repeated in these runs: there is no interval to show.</p>\n";
    } else {
        for (std::size_t r = 1; r < page.runs.size(); ++r)
            out += "<p class=\"dim\">Ratio " + std::to_string(r + 1) + " / 1: the median on " +
                   escape(page.labels[r]) + " over the median on " + escape(page.labels[0]) +
                   " (below 1: faster).</p>\n";
        out += table;
    }
    if (singles > 0)
        out += "<p class=\"dim\">" + std::to_string(singles) +
               " timings are single measurements without an interval (cases that time nothing); they are in "
               "results.json.</p>\n";
    out += build_time_plot(page, plots);
    out += trace_rate_plot(page, plots);
    return out + "</section>\n";
}

}  // namespace asb::report::html
