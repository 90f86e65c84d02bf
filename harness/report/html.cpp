// report.html: one self-contained offline page comparing runs side by side. Tables are plain HTML;
// every plot is a canvas that the page's own script fills with Chart.js from the embedded data block.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "report/detail.hpp"
#include "report/report.hpp"

namespace asb::report {

namespace {

using Json = nlohmann::ordered_json;
using result::CaseResult;
using result::RunResult;

std::string html_escape(std::string_view text) {
    std::string out;
    for (char c : detail::sanitize_utf8(text)) {
        const auto byte = static_cast<unsigned char>(c);
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&#39;";
                break;
            case '\n':
            case '\t':
                out += c;
                break;
            default:
                if (byte < 0x20 || byte == 0x7F) {
                    out += "\xEF\xBF\xBD";
                } else {
                    out += c;
                }
        }
    }
    return out;
}

// Text placed inside <script>: nothing in it may close the element.
std::string script_safe(std::string text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
            out += "<\\/";
            ++i;
        } else {
            out += text[i];
        }
    }
    return out;
}

// JSON for a <script type="application/json"> block: '<', '>' and '&' only occur inside strings,
// where their \u escapes mean the same.
std::string json_for_script(const Json& value) {
    const std::string dumped = value.dump(-1, ' ', false, Json::error_handler_t::replace);
    std::string out;
    out.reserve(dumped.size());
    for (char c : dumped) {
        if (c == '<') {
            out += "\\u003c";
        } else if (c == '>') {
            out += "\\u003e";
        } else if (c == '&') {
            out += "\\u0026";
        } else {
            out += c;
        }
    }
    return out;
}

// A finite double for the plots; null for NaN and infinities (Chart.js leaves a gap).
Json plot_number(double value) {
    if (!std::isfinite(value)) return nullptr;
    return value;
}

bool starts_with(std::string_view text, std::string_view prefix) {
    return text.size() >= prefix.size() && text.compare(0, prefix.size(), prefix) == 0;
}

std::optional<double> parse_number(const std::string& text) {
    if (text.empty()) return std::nullopt;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
    return value;
}

std::string run_label(const RunResult& run) {
    return (run.device.name.empty() ? std::string("unknown device") : run.device.name) + " (" + run.run_id +
           ")";
}

std::vector<std::string> run_labels(const std::vector<RunResult>& runs) {
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        std::string label = run_label(runs[i]);
        if (std::count(labels.begin(), labels.end(), label) > 0) label += " #" + std::to_string(i + 1);
        labels.push_back(label);
    }
    return labels;
}

const CaseResult* find_case(const RunResult& run, const std::string& name) {
    for (const auto& case_result : run.cases) {
        if (case_result.name == name) return &case_result;
    }
    return nullptr;
}

std::vector<std::string> all_case_names(const std::vector<RunResult>& runs) {
    std::set<std::string> names;
    for (const auto& run : runs) {
        for (const auto& case_result : run.cases) names.insert(case_result.name);
    }
    return {names.begin(), names.end()};
}

// Values of one metric family ("compaction_ratio:<name>") of a case, by <name>.
std::map<std::string, double> metric_family(const CaseResult& case_result, std::string_view prefix) {
    std::map<std::string, double> values;
    for (const auto& [key, value] : case_result.metrics) {
        if (key.size() > prefix.size() && starts_with(key, prefix)) values[key.substr(prefix.size())] = value;
    }
    return values;
}

std::map<std::string, double> compaction_ratios(const CaseResult& case_result) {
    auto ratios = metric_family(case_result, "compaction_ratio:");
    if (!ratios.empty()) return ratios;
    for (const auto& build : case_result.builds) {
        if (build.compacted_size && build.acceleration_structure_size > 0) {
            ratios[build.structure] = static_cast<double>(*build.compacted_size) /
                                      static_cast<double>(build.acceleration_structure_size);
        }
    }
    return ratios;
}

struct Axis {
    std::string label;
    bool log = false;
};

Json axis_json(const Axis& axis) {
    return Json{{"label", axis.label}, {"log", axis.log}};
}

// A bar plot: one dataset per run over shared labels; missing values are null.
Json bar_plot(const std::string& id, const std::string& title, const Axis& y_axis,
              const std::vector<std::string>& run_names,
              const std::vector<std::map<std::string, double>>& values_per_run) {
    std::set<std::string> label_set;
    for (const auto& values : values_per_run) {
        for (const auto& [label, value] : values) label_set.insert(label);
    }
    const std::vector<std::string> labels(label_set.begin(), label_set.end());
    Json datasets = Json::array();
    for (std::size_t run = 0; run < values_per_run.size(); ++run) {
        Json values = Json::array();
        for (const auto& label : labels) {
            auto found = values_per_run[run].find(label);
            const bool usable = found != values_per_run[run].end() && (!y_axis.log || found->second > 0);
            values.push_back(usable ? plot_number(found->second) : Json(nullptr));
        }
        datasets.push_back(Json{{"label", run_names[run]}, {"values", std::move(values)}});
    }
    return Json{{"id", id},
                {"chart", "bar"},
                {"title", title},
                {"x", axis_json({})},
                {"y", axis_json(y_axis)},
                {"labels", labels},
                {"datasets", std::move(datasets)}};
}

struct Point {
    double x = 0, y = 0;
    std::string name;
};

Json scatter_plot(const std::string& id, const std::string& title, const Axis& x_axis, const Axis& y_axis,
                  bool line, const std::vector<std::pair<std::string, std::vector<Point>>>& series) {
    Json datasets = Json::array();
    for (const auto& [label, points] : series) {
        Json data = Json::array();
        for (const auto& point : points) {
            if (!std::isfinite(point.x) || !std::isfinite(point.y)) continue;
            if ((x_axis.log && point.x <= 0) || (y_axis.log && point.y <= 0)) continue;
            data.push_back(Json{{"x", point.x}, {"y", point.y}, {"name", point.name}});
        }
        datasets.push_back(Json{{"label", label}, {"points", std::move(data)}});
    }
    return Json{{"id", id},
                {"chart", "scatter"},
                {"line", line},
                {"title", title},
                {"x", axis_json(x_axis)},
                {"y", axis_json(y_axis)},
                {"datasets", std::move(datasets)}};
}

bool plot_has_data(const Json& plot) {
    for (const auto& dataset : plot["datasets"]) {
        if (dataset.contains("points") && !dataset["points"].empty()) return true;
        if (dataset.contains("values")) {
            for (const auto& value : dataset["values"]) {
                if (!value.is_null()) return true;
            }
        }
    }
    return false;
}

// One plot, as page section and as data.
struct Plot {
    std::string kind;  // data-plot attribute
    std::string heading;
    std::string empty_text;  // shown instead of the canvas when there is nothing to draw
    Json spec;
    std::string extra_attributes;
};

std::optional<double> build_seconds(const CaseResult& case_result, const result::BuildRecord& build) {
    const std::string key =
        build.structure == "tlas" ? std::string("tlas_build") : "blas_build:" + build.structure;
    auto timing = case_result.timings.find(key);
    if (timing != case_result.timings.end() && timing->second.median > 0) return timing->second.median;
    return build.device_seconds;
}

std::vector<Plot> make_plots(const std::vector<RunResult>& runs, const std::vector<std::string>& names,
                             const std::vector<result::BaselineChange>* changes) {
    std::vector<Plot> plots;
    const auto case_names = all_case_names(runs);

    {  // build time against triangle count
        std::vector<std::pair<std::string, std::vector<Point>>> series;
        for (std::size_t r = 0; r < runs.size(); ++r) {
            std::vector<Point> points;
            for (const auto& case_result : runs[r].cases) {
                for (const auto& build : case_result.builds) {
                    if (build.operation != "build" && build.operation != "batched_build") continue;
                    if (auto seconds = build_seconds(case_result, build)) {
                        points.push_back({static_cast<double>(build.primitive_count), *seconds,
                                          case_result.name + " / " + build.structure});
                    }
                }
            }
            series.emplace_back(names[r], std::move(points));
        }
        plots.push_back({"build-time", "Build time against primitive count",
                         "No timed structure builds in these runs.",
                         scatter_plot("plot-build-time", "Build time (s) against primitives",
                                      {"primitives", true}, {"seconds", true}, false, series),
                         ""});
    }

    auto per_case_family = [&](std::string_view prefix, bool use_compaction) {
        std::vector<std::map<std::string, double>> per_run;
        for (const auto& run : runs) {
            std::map<std::string, double> values;
            for (const auto& case_result : run.cases) {
                const auto family =
                    use_compaction ? compaction_ratios(case_result) : metric_family(case_result, prefix);
                for (const auto& [item, value] : family) values[case_result.name + " / " + item] = value;
            }
            per_run.push_back(std::move(values));
        }
        return per_run;
    };

    plots.push_back({"trace-rate", "Trace rate per case", "No trace rates in these runs.",
                     bar_plot("plot-trace-rate", "Rays per second (case / batch)", {"rays per second", true},
                              names, per_case_family("trace_rays_per_second:", false)),
                     ""});
    plots.push_back({"compaction", "Compaction ratio per BLAS", "No compaction in these runs.",
                     bar_plot("plot-compaction", "Compacted size / original size (case / structure)",
                              {"ratio", false}, names, per_case_family("", true)),
                     ""});
    plots.push_back(
        {"update-rebuild", "Update against rebuild", "No update/rebuild comparisons in these runs.",
         bar_plot("plot-update-rebuild", "Update time / rebuild time (case / structure)",
                  {"update / rebuild", false}, names, per_case_family("update_over_rebuild:", false)),
         ""});

    {  // timing relative error against time spent
        std::vector<std::pair<std::string, std::vector<Point>>> series;
        for (std::size_t r = 0; r < runs.size(); ++r) {
            std::vector<Point> points;
            for (const auto& case_result : runs[r].cases) {
                for (const auto& [key, stats] : case_result.timings) {
                    points.push_back(
                        {stats.time_spent, stats.relative_error, case_result.name + " / " + key});
                }
            }
            series.emplace_back(names[r], std::move(points));
        }
        plots.push_back(
            {"timing-error", "Timing: relative error against time spent", "No timings in these runs.",
             scatter_plot("plot-timing-error", "Relative error of the median against seconds spent",
                          {"seconds spent measuring", true}, {"relative error", true}, false, series),
             ""});
    }

    // Stress curves: metrics "stress:<series>:<x>", one plot per case, a line per run and series.
    std::size_t stress_index = 0;
    for (const auto& case_name : case_names) {
        std::vector<std::pair<std::string, std::vector<Point>>> series;
        std::set<std::string> series_names;
        for (std::size_t r = 0; r < runs.size(); ++r) {
            const CaseResult* case_result = find_case(runs[r], case_name);
            if (!case_result) continue;
            std::map<std::string, std::vector<Point>> by_series;
            for (const auto& [key, value] : case_result->metrics) {
                if (!starts_with(key, "stress:")) continue;
                const std::string rest = key.substr(7);
                const auto colon = rest.rfind(':');
                if (colon == std::string::npos || colon == 0) continue;
                const auto x = parse_number(rest.substr(colon + 1));
                if (!x) continue;
                const std::string series_name = rest.substr(0, colon);
                by_series[series_name].push_back({*x, value, series_name + " = " + rest.substr(colon + 1)});
            }
            for (auto& [series_name, points] : by_series) {
                std::sort(points.begin(), points.end(),
                          [](const Point& a, const Point& b) { return a.x < b.x; });
                series_names.insert(series_name);
                series.emplace_back(series_name + " (" + names[r] + ")", std::move(points));
            }
        }
        if (series.empty()) continue;
        std::string x_label;
        for (const auto& series_name : series_names) x_label += (x_label.empty() ? "" : ", ") + series_name;
        const std::string id = "plot-stress-" + std::to_string(stress_index++);
        plots.push_back({"stress", "Stress: " + case_name, "",
                         scatter_plot(id, case_name + ": error (ulps) against " + x_label, {x_label, false},
                                      {"error (ulps)", false}, true, series),
                         " data-case=\"" + html_escape(case_name) + "\""});
    }

    {  // watertightness violations per case
        std::vector<std::map<std::string, double>> per_run;
        for (const auto& run : runs) {
            std::map<std::string, double> values;
            for (const auto& case_result : run.cases) {
                if (case_result.batches.empty()) continue;
                uint64_t violations = 0;
                for (const auto& batch : case_result.batches) violations += batch.watertight_violations;
                values[case_result.name] = static_cast<double>(violations);
            }
            per_run.push_back(std::move(values));
        }
        plots.push_back({"watertight", "Watertightness violations per case",
                         "No checked batches in these runs.",
                         bar_plot("plot-watertight", "Watertightness violations (misses and double hits)",
                                  {"violations", false}, names, per_run),
                         ""});
    }

    if (changes && !changes->empty()) {
        std::map<std::string, double> regressions, other;
        for (const auto& change : *changes) {
            regressions[change.kind] += change.regression ? 1 : 0;
            other[change.kind] += change.regression ? 0 : 1;
        }
        plots.push_back({"changes", "Changes against the baseline", "",
                         bar_plot("plot-changes", "Changes against the baseline by kind", {"changes", false},
                                  {"regressions", "other changes"}, {regressions, other}),
                         ""});
    }
    return plots;
}

std::string verdict_cell(const CaseResult* case_result) {
    if (!case_result) return "<td class=\"absent\">-</td>";
    const std::string verdict(result::to_string(case_result->verdict));
    return "<td class=\"verdict v-" + verdict + "\" title=\"" + html_escape(case_result->reason) + "\">" +
           verdict + "</td>";
}

std::string run_header_cells(const std::vector<std::string>& names, int colspan) {
    std::string out;
    for (const auto& name : names) {
        out += "<th" + (colspan > 1 ? " colspan=\"" + std::to_string(colspan) + "\"" : std::string()) + ">" +
               html_escape(name) + "</th>";
    }
    return out;
}

std::string runs_section(const std::vector<RunResult>& runs, const std::vector<std::string>& names) {
    std::string out =
        "<section id=\"runs\"><h2>Runs</h2>\n<table><tr><th>Run</th><th>Device</th><th>Driver</th>"
        "<th>Vulkan</th><th>Baseline key</th><th>Started (UTC)</th><th>Duration</th><th>Cases</th>"
        "<th>Complete</th><th>asbench</th></tr>\n";
    for (std::size_t r = 0; r < runs.size(); ++r) {
        const auto& run = runs[r];
        out += "<tr><td>" + html_escape(names[r]) + "</td><td>" + html_escape(run.device.name) + "</td><td>" +
               html_escape(run.device.driver_name + " " + run.device.driver_version) + "</td><td>" +
               html_escape(run.device.api_version) + "</td><td>" + html_escape(run.device.baseline_key) +
               "</td><td>" + html_escape(run.started_utc) + "</td><td>" +
               detail::format_seconds(run.duration_seconds) + "</td><td>" + std::to_string(run.cases.size()) +
               "</td>" + (run.complete ? "<td>yes</td>" : "<td class=\"incomplete\">INCOMPLETE</td>") +
               "<td>" + html_escape(run.asbench_version) + "</td></tr>\n";
    }
    return out + "</table></section>\n";
}

std::string verdict_section(const std::vector<RunResult>& runs, const std::vector<std::string>& names,
                            const std::vector<std::string>& case_names) {
    std::string out = "<section id=\"verdicts\"><h2>Verdicts</h2>\n";
    if (case_names.empty()) return out + "<p>No case ran.</p></section>\n";
    out +=
        "<table class=\"verdicts\"><tr><th>Case</th><th>Tier</th>" + run_header_cells(names, 1) + "</tr>\n";
    for (const auto& case_name : case_names) {
        std::string tier;
        std::string cells;
        for (const auto& run : runs) {
            const CaseResult* case_result = find_case(run, case_name);
            if (case_result && tier.empty()) tier = case_result->tier;
            cells += verdict_cell(case_result);
        }
        out += "<tr><td>" + html_escape(case_name) + "</td><td>" + html_escape(tier) + "</td>" + cells +
               "</tr>\n";
    }
    return out + "</table></section>\n";
}

std::string sizes_section(const std::vector<RunResult>& runs, const std::vector<std::string>& names,
                          const std::vector<std::string>& case_names) {
    std::string out = "<section id=\"sizes\"><h2>Structure sizes</h2>\n";
    // Rows: (case, structure, operation) in the order first seen over the runs.
    std::vector<std::tuple<std::string, std::string, std::string>> rows;
    for (const auto& case_name : case_names) {
        for (const auto& run : runs) {
            const CaseResult* case_result = find_case(run, case_name);
            if (!case_result) continue;
            for (const auto& build : case_result->builds) {
                auto row = std::make_tuple(case_name, build.structure, build.operation);
                if (std::find(rows.begin(), rows.end(), row) == rows.end()) rows.push_back(row);
            }
        }
    }
    if (rows.empty()) return out + "<p>No structure was built in these runs.</p></section>\n";
    out +=
        "<table class=\"sizes\"><tr><th rowspan=\"2\">Case</th><th rowspan=\"2\">Structure</th>"
        "<th rowspan=\"2\">Operation</th>" +
        run_header_cells(names, 5) + "</tr>\n<tr>";
    for (std::size_t r = 0; r < runs.size(); ++r) {
        out += "<th>Primitives</th><th>Size</th><th>Build scratch</th><th>Compacted</th><th>Serialized</th>";
    }
    out += "</tr>\n";
    auto optional_bytes = [](const std::optional<uint64_t>& bytes) {
        return bytes ? detail::format_bytes(*bytes) : std::string("-");
    };
    for (const auto& [case_name, structure, operation] : rows) {
        out += "<tr><td>" + html_escape(case_name) + "</td><td>" + html_escape(structure) + "</td><td>" +
               html_escape(operation) + "</td>";
        for (const auto& run : runs) {
            const CaseResult* case_result = find_case(run, case_name);
            const result::BuildRecord* found = nullptr;
            if (case_result) {
                for (const auto& build : case_result->builds) {
                    if (build.structure == structure && build.operation == operation) {
                        found = &build;
                        break;
                    }
                }
            }
            if (!found) {
                out += "<td colspan=\"5\" class=\"absent\">-</td>";
                continue;
            }
            out += "<td>" + std::to_string(found->primitive_count) + "</td><td>" +
                   detail::format_bytes(found->acceleration_structure_size) + "</td><td>" +
                   detail::format_bytes(found->build_scratch_size) + "</td><td>" +
                   optional_bytes(found->compacted_size) + "</td><td>" +
                   optional_bytes(found->serialized_size) + "</td>";
        }
        out += "</tr>\n";
    }
    out += "</table>\n";

    // Compaction ratios.
    out += "<h3>Compaction ratios</h3>\n";
    std::vector<std::pair<std::string, std::string>> ratio_rows;
    std::vector<std::map<std::string, std::map<std::string, double>>> ratios_per_run(runs.size());
    for (std::size_t r = 0; r < runs.size(); ++r) {
        for (const auto& case_result : runs[r].cases)
            ratios_per_run[r][case_result.name] = compaction_ratios(case_result);
    }
    for (const auto& case_name : case_names) {
        for (const auto& ratios : ratios_per_run) {
            auto found = ratios.find(case_name);
            if (found == ratios.end()) continue;
            for (const auto& [structure, ratio] : found->second) {
                auto row = std::make_pair(case_name, structure);
                if (std::find(ratio_rows.begin(), ratio_rows.end(), row) == ratio_rows.end())
                    ratio_rows.push_back(row);
            }
        }
    }
    if (ratio_rows.empty()) return out + "<p>No compaction in these runs.</p></section>\n";
    out += "<table class=\"compaction\"><tr><th>Case</th><th>Structure</th>" + run_header_cells(names, 1) +
           "</tr>\n";
    for (const auto& [case_name, structure] : ratio_rows) {
        out += "<tr><td>" + html_escape(case_name) + "</td><td>" + html_escape(structure) + "</td>";
        for (const auto& ratios : ratios_per_run) {
            auto found_case = ratios.find(case_name);
            std::optional<double> ratio;
            if (found_case != ratios.end()) {
                auto found = found_case->second.find(structure);
                if (found != found_case->second.end()) ratio = found->second;
            }
            out += ratio ? "<td>" + detail::format_ratio(*ratio) + "</td>"
                         : std::string("<td class=\"absent\">-</td>");
        }
        out += "</tr>\n";
    }
    return out + "</table></section>\n";
}

std::string coverage_section(const std::vector<RunResult>& runs, const std::vector<std::string>& names) {
    std::string out = "<section id=\"coverage\"><h2>Coverage matrix</h2>\n";
    // item -> case -> (run -> case result)
    std::map<std::string, std::map<std::string, std::map<std::size_t, const CaseResult*>>> matrix;
    for (std::size_t r = 0; r < runs.size(); ++r) {
        for (const auto& case_result : runs[r].cases) {
            for (const auto& [key, value] : case_result.facts) {
                if (key.size() > 7 && starts_with(key, "covers:"))
                    matrix[key.substr(7)][case_result.name][r] = &case_result;
            }
        }
    }
    if (matrix.empty())
        return out + "<p>No case declares what it covers (facts \"covers:&lt;item&gt;\").</p></section>\n";
    out +=
        "<table class=\"coverage\"><tr><th>Item</th><th>Case</th>" + run_header_cells(names, 1) + "</tr>\n";
    for (const auto& [item, cases] : matrix) {
        bool first = true;
        for (const auto& [case_name, per_run] : cases) {
            out += "<tr>";
            if (first) {
                out += "<td rowspan=\"" + std::to_string(cases.size()) + "\">" + html_escape(item) + "</td>";
                first = false;
            }
            out += "<td>" + html_escape(case_name) + "</td>";
            for (std::size_t r = 0; r < runs.size(); ++r) {
                auto found = per_run.find(r);
                out += verdict_cell(found == per_run.end() ? nullptr : found->second);
            }
            out += "</tr>\n";
        }
    }
    return out + "</table></section>\n";
}

std::string changes_section(const std::vector<result::BaselineChange>* changes) {
    std::string out = "<section id=\"changes\"><h2>Changes against the baseline</h2>\n";
    if (!changes) return out + "<p>No baseline comparison was made.</p></section>\n";
    if (changes->empty()) return out + "<p>No change against the baseline.</p></section>\n";
    out += "<table class=\"changes\"><tr><th>Case</th><th>Kind</th><th>Change</th><th>Regression</th></tr>\n";
    for (const auto& change : *changes) {
        out += std::string("<tr") + (change.regression ? " class=\"regression\"" : "") + "><td>" +
               html_escape(change.case_name) + "</td><td>" + html_escape(change.kind) + "</td><td>" +
               html_escape(change.text) + "</td><td>" + (change.regression ? "yes" : "no") + "</td></tr>\n";
    }
    return out + "</table></section>\n";
}

std::string problems_section(const std::vector<RunResult>& runs, const std::vector<std::string>& names) {
    std::string out = "<section id=\"problems\"><h2>Cases that did not pass</h2>\n";
    bool any = false;
    for (std::size_t r = 0; r < runs.size(); ++r) {
        for (const auto& case_result : runs[r].cases) {
            if (case_result.verdict == result::Verdict::passed) continue;
            any = true;
            out += "<details><summary>" + html_escape(case_result.name) + " on " + html_escape(names[r]) +
                   ": " + std::string(result::to_string(case_result.verdict)) + "</summary>\n<ul>";
            if (!case_result.reason.empty())
                out += "<li>Reason: " + html_escape(case_result.reason) + "</li>";
            for (const auto& line : detail::first_mismatch_lines(case_result, 20, true)) {
                out += "<li><code>" + html_escape(line) + "</code></li>";
            }
            for (const auto& message : case_result.validation_messages) {
                out += "<li>Validation: " + html_escape(message) + "</li>";
            }
            out += "</ul></details>\n";
        }
    }
    if (!any) out += "<p>Every case passed.</p>\n";
    return out + "</section>\n";
}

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

constexpr const char* page_style = R"css(
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
.v-passed { background: #d6f5d6; } .v-expected_failure { background: #e8f0d0; }
.v-skipped { background: #eee; color: #666; } .absent { color: #999; }
.v-failed, .v-unexpected_pass { background: #f7c6c6; } .v-error, .v-crashed, .v-timed_out { background: #f5a3a3; }
.incomplete, .banner { background: #ffe08a; font-weight: bold; }
.banner { padding: 0.6em; border: 2px solid #c90; }
tr.regression td { background: #fbd3d3; }
.plot { position: relative; height: 360px; max-width: 1100px; margin-bottom: 1.5em; }
.notice { background: #eef; padding: 0.6em; border: 1px solid #99c; }
)css";

// Turns the plot specs of the data block into Chart.js charts.
constexpr const char* page_script = R"js(
(function () {
  var errors = window.asbenchErrors;
  var rendered = 0;
  var data = null;
  try {
    data = JSON.parse(document.getElementById('asbench-data').textContent);
  } catch (e) {
    errors.push('asbench-data: ' + (e && e.message ? e.message : String(e)));
  }
  var palette = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f',
                 '#bcbd22', '#17becf'];
  function color(i) { return palette[i % palette.length]; }
  function axis(spec) {
    var a = { type: spec.log ? 'logarithmic' : 'linear' };
    if (spec.label) a.title = { display: true, text: spec.label };
    return a;
  }
  function config(plot) {
    var options = { animation: false, responsive: true, maintainAspectRatio: false,
                    plugins: { title: { display: true, text: plot.title } } };
    if (plot.chart === 'bar') {
      options.scales = { x: { type: 'category' }, y: axis(plot.y) };
      return { type: 'bar', options: options, data: { labels: plot.labels,
        datasets: plot.datasets.map(function (d, i) {
          return { label: d.label, data: d.values, backgroundColor: color(i), borderColor: color(i) };
        }) } };
    }
    if (plot.chart === 'scatter') {
      options.scales = { x: axis(plot.x), y: axis(plot.y) };
      options.plugins.tooltip = { callbacks: { label: function (ctx) {
        var p = ctx.raw || {};
        return (p.name ? p.name + ': ' : '') + '(' + p.x + ', ' + p.y + ')';
      } } };
      return { type: 'scatter', options: options, data: {
        datasets: plot.datasets.map(function (d, i) {
          return { label: d.label, data: d.points, showLine: !!plot.line, backgroundColor: color(i),
                   borderColor: color(i) };
        }) } };
    }
    throw new Error('unknown chart type ' + plot.chart);
  }
  if (data && typeof Chart !== 'undefined') {
    (data.plots || []).forEach(function (plot) {
      try {
        var canvas = document.getElementById(plot.id);
        if (!canvas) throw new Error('no canvas with id ' + plot.id);
        new Chart(canvas.getContext('2d'), config(plot));
        canvas.setAttribute('data-rendered', 'true');
        rendered += 1;
      } catch (e) {
        errors.push(plot.id + ': ' + (e && e.message ? e.message : String(e)));
      }
    });
  }
  window.asbenchChartJs = typeof Chart !== 'undefined';
  window.asbenchRendered = rendered;
  var root = document.documentElement;
  root.setAttribute('data-asbench-chartjs', String(window.asbenchChartJs));
  root.setAttribute('data-asbench-rendered', String(rendered));
  root.setAttribute('data-asbench-errors', JSON.stringify(errors));
})();
)js";

}  // namespace

std::vector<std::filesystem::path> default_chartjs_candidates() {
    const std::filesystem::path folder = "/usr/share/javascript/chart.js";
    return {folder / "chart.umd.min.js", folder / "chart.umd.js", folder / "chart.min.js",
            folder / "Chart.min.js", folder / "chart.js"};
}

std::string report_html(const std::vector<RunResult>& runs, const HtmlOptions& options) {
    // One run compared with a baseline shows its changes; side by side, each run's verdicts do.
    const std::vector<result::BaselineChange>* changes =
        runs.size() == 1 && runs.front().baseline ? &runs.front().baseline->changes : nullptr;
    const auto names = run_labels(runs);
    const auto case_names = all_case_names(runs);
    const auto plots = make_plots(runs, names, changes);
    const auto chartjs = load_chartjs(options);

    Json data_runs = Json::array();
    for (std::size_t r = 0; r < runs.size(); ++r) {
        std::map<std::string, std::string> verdicts;
        for (const auto& case_result : runs[r].cases) {
            verdicts[case_result.name] = std::string(result::to_string(case_result.verdict));
        }
        data_runs.push_back(Json{{"label", names[r]},
                                 {"run_id", runs[r].run_id},
                                 {"device", runs[r].device.name},
                                 {"driver", runs[r].device.driver_name + " " + runs[r].device.driver_version},
                                 {"baseline_key", runs[r].device.baseline_key},
                                 {"complete", runs[r].complete},
                                 {"verdicts", verdicts}});
    }
    Json data_plots = Json::array();
    for (const auto& plot : plots) {
        if (plot_has_data(plot.spec)) data_plots.push_back(plot.spec);
    }
    Json data{{"schema", "asbench-report-data-1"},
              {"runs", std::move(data_runs)},
              {"plots", data_plots},
              {"chartjs", chartjs ? Json(chartjs->first.string()) : Json(nullptr)}};

    std::string title = "asbench report";
    if (runs.size() == 1) title += ": " + runs.front().run_id;

    std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                      html_escape(title) + "</title>\n<style>" + page_style + "</style>\n";
    // The page's state is also mirrored onto <html> (data-asbench-errors, data-asbench-rendered,
    // data-asbench-chartjs), where a headless browser's DOM dump shows it.
    out +=
        "<script>window.asbenchErrors = []; window.addEventListener('error', function (e) { "
        "window.asbenchErrors.push(String(e.message)); document.documentElement.setAttribute("
        "'data-asbench-errors', JSON.stringify(window.asbenchErrors)); });</script>\n";
    if (chartjs) out += "<script>\n" + script_safe(chartjs->second) + "\n</script>\n";
    out += "</head>\n<body>\n<h1>" + html_escape(title) + "</h1>\n";
    for (std::size_t r = 0; r < runs.size(); ++r) {
        if (!runs[r].complete) {
            out += "<p class=\"banner\" data-incomplete=\"true\">INCOMPLETE RUN: " + html_escape(names[r]) +
                   " was interrupted; only " + std::to_string(runs[r].cases.size()) +
                   " case(s) finished.</p>\n";
        }
    }
    if (runs.empty()) out += "<p>No run to show.</p>\n";
    if (!chartjs) {
        out +=
            "<p class=\"notice\" id=\"chartjs-missing\">The plots need Chart.js, which was not found: "
            "install "
            "Debian's package libjs-chart.js (or give its file to the report) and write the report again. "
            "The "
            "tables below are complete without it.</p>\n";
    }
    out += runs_section(runs, names);
    out += verdict_section(runs, names, case_names);
    out += sizes_section(runs, names, case_names);

    out += "<section id=\"plots\"><h2>Plots</h2>\n";
    for (const auto& plot : plots) {
        const std::string id = plot.spec["id"].get<std::string>();
        out += "<h3>" + html_escape(plot.heading) + "</h3>\n";
        if (plot_has_data(plot.spec)) {
            out += "<div class=\"plot\"><canvas id=\"" + html_escape(id) + "\" data-plot=\"" +
                   html_escape(plot.kind) + "\"" + plot.extra_attributes + "></canvas></div>\n";
        } else {
            out += "<p class=\"no-data\" data-plot-empty=\"" + html_escape(plot.kind) + "\">" +
                   html_escape(plot.empty_text) + "</p>\n";
        }
    }
    out += "</section>\n";

    out += coverage_section(runs, names);
    out += changes_section(changes);
    out += problems_section(runs, names);

    out += "<script type=\"application/json\" id=\"asbench-data\">" + json_for_script(data) + "</script>\n";
    out += std::string("<script>") + page_script + "</script>\n</body>\n</html>\n";
    return out;
}

}  // namespace asb::report
