// report.html's shared pieces (html_parts.hpp): escaping, labels, formatting, many-part
// families and the collapsible, filterable long tables.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "report/detail.hpp"
#include "report/html_parts.hpp"
#include "report/markup.hpp"

namespace asb::report::html {

std::string escape(std::string_view text) {
    return detail::escape_markup(text, [](char c, std::string& out) {
        const auto byte = static_cast<unsigned char>(c);
        switch (c) {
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
                // Control characters would make the page invalid; U+FFFD shows that one was there.
                out += (byte < 0x20 || byte == 0x7F) ? std::string("\xEF\xBF\xBD") : std::string(1, c);
        }
    });
}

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

// '<', '>' and '&' only occur inside JSON strings, where their \u escapes mean the same.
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

std::string id_part(std::string_view text) {
    std::string out;
    for (char c : text) {
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                           c == '_' || c == '-';
        out += plain ? c : '_';
    }
    return out;
}

std::string format_duration(double seconds) {
    if (!std::isfinite(seconds)) return detail::format_si(seconds);
    const double magnitude = std::fabs(seconds);
    if (magnitude == 0) return "0 s";
    if (magnitude < 1e-6) return detail::format_double("%.3g", seconds * 1e9) + " ns";
    if (magnitude < 1e-3) return detail::format_double("%.3g", seconds * 1e6) + " \xC2\xB5s";
    if (magnitude < 1) return detail::format_double("%.3g", seconds * 1e3) + " ms";
    return detail::format_double("%.3g", seconds) + " s";
}

std::string format_duration_range(double low, double high) {
    if (!std::isfinite(low) || !std::isfinite(high))
        return format_duration(low) + " \xE2\x80\x93 " + format_duration(high);
    // Both in the unit of the larger end, which then shows once: "5.47 – 5.53 ms".
    const std::string high_text = format_duration(high);
    const auto space = high_text.rfind(' ');
    const std::string unit = high_text.substr(space + 1);
    const double scale = unit == "ns" ? 1e9 : unit == "s" ? 1 : unit == "ms" ? 1e3 : 1e6;
    return detail::format_double("%.3g", low * scale) + " \xE2\x80\x93 " + high_text;
}

double median_of(std::vector<double> values) {
    if (values.empty()) return 0;
    std::sort(values.begin(), values.end());
    const std::size_t half = values.size() / 2;
    return values.size() % 2 == 1 ? values[half] : (values[half - 1] + values[half]) / 2;
}

namespace {

// Columns are narrow: the baseline key says device and driver in a few characters.
std::vector<std::string> short_labels(const std::vector<RunResult>& runs) {
    auto base = [](const RunResult& run) {
        if (!run.device.baseline_key.empty()) return run.device.baseline_key;
        if (!run.device.name.empty()) return run.device.name;
        return run.run_id.empty() ? std::string("run") : run.run_id;
    };
    std::vector<std::string> labels;
    for (const auto& run : runs) labels.push_back(base(run));
    std::vector<std::string> unique;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        std::string label = labels[i];
        if (std::count(labels.begin(), labels.end(), label) > 1) label += " (" + runs[i].run_id + ")";
        if (std::count(unique.begin(), unique.end(), label) > 0) label += " #" + std::to_string(i + 1);
        unique.push_back(label);
    }
    return unique;
}

int tier_rank(const std::string& tier) {
    static const std::vector<std::string> order = {"quick", "full", "stress", "perf"};
    const auto found = std::find(order.begin(), order.end(), tier);
    return found == order.end() ? static_cast<int>(order.size()) : static_cast<int>(found - order.begin());
}

}  // namespace

PageRuns::PageRuns(const std::vector<RunResult>& runs_) : runs(runs_), labels(short_labels(runs_)) {
    std::set<std::string> names;
    for (const auto& run : runs) {
        for (const auto& case_result : run.cases) names.insert(case_result.name);
    }
    case_names.assign(names.begin(), names.end());
    std::map<std::string, std::vector<std::string>> by_tier;
    for (const auto& name : case_names) by_tier[tier_of(*this, name)].push_back(name);
    for (auto& [tier, members] : by_tier) tiers.emplace_back(tier, std::move(members));
    std::stable_sort(tiers.begin(), tiers.end(),
                     [](const auto& a, const auto& b) { return tier_rank(a.first) < tier_rank(b.first); });
}

const CaseResult* find_case(const RunResult& run, const std::string& name) {
    for (const auto& case_result : run.cases) {
        if (case_result.name == name) return &case_result;
    }
    return nullptr;
}

std::string tier_of(const PageRuns& page, const std::string& case_name) {
    for (const auto& run : page.runs) {
        if (const CaseResult* found = find_case(run, case_name)) return found->tier;
    }
    return {};
}

std::string verdict_class(result::Verdict verdict) {
    return "v-" + std::string(result::to_string(verdict));
}

std::string verdict_badge(result::Verdict verdict) {
    const std::string name(result::to_string(verdict));
    return "<span class=\"badge " + verdict_class(verdict) + "\">" + name + "</span>";
}

std::string verdict_cell(const CaseResult* case_result) {
    if (!case_result) return "<td class=\"absent\" data-verdict=\"-\">-</td>";
    const std::string name(result::to_string(case_result->verdict));
    return "<td class=\"verdict " + verdict_class(case_result->verdict) + "\" data-verdict=\"" + name +
           "\" title=\"" + escape(case_result->reason) + "\">" +
           escape(detail::verdict_with_detail(*case_result)) + "</td>";
}

uint64_t warning_count(const CaseResult& case_result) {
    uint64_t total = 0;
    for (const auto& batch : case_result.batches) total += batch.warnings;
    return total;
}

std::vector<Family> families(const std::vector<std::string>& names, std::size_t min_parts) {
    auto stem = [](const std::string& name) {
        std::size_t end = name.size();
        while (end > 0 && name[end - 1] >= '0' && name[end - 1] <= '9') --end;
        return end == name.size() ? name + "\x01" : name.substr(0, end);  // no digits: never shared
    };
    std::map<std::string, std::vector<std::string>> by_stem;
    for (const auto& name : names) by_stem[stem(name)].push_back(name);
    std::vector<Family> out;
    std::set<std::string> placed;
    for (const auto& name : names) {
        if (placed.count(name)) continue;
        const auto& members = by_stem[stem(name)];
        if (members.size() >= min_parts) {
            // "blas_build:part000 … part255": the last without what the stem says before its ':'.
            const std::string shared = stem(name);
            const auto colon = shared.rfind(':');
            const std::string last =
                colon == std::string::npos ? members.back() : members.back().substr(colon + 1);
            out.push_back({members.front() + " \xE2\x80\xA6 " + last, members});
            placed.insert(members.begin(), members.end());
        } else {
            out.push_back({name, {name}});
            placed.insert(name);
        }
    }
    return out;
}

namespace {

// Rows holding a folded table of parts belong to the row above them: they are not counted.
std::size_t counted_rows(const TableGroup& group) {
    return static_cast<std::size_t>(
        std::count_if(group.rows.begin(), group.rows.end(),
                      [](const std::string& row) { return !starts_with(row, "<tr class=\"parts\">"); }));
}

}  // namespace

std::size_t row_count(const LongTable& table) {
    std::size_t rows = 0;
    for (const auto& group : table.groups) rows += counted_rows(group);
    return rows;
}

std::string long_table(const LongTable& table) {
    std::string out = std::string("<details class=\"long\"") + (table.open ? " open" : "") + " id=\"" +
                      escape(table.id) + "-box\"><summary>" + table.summary + "</summary>\n";
    out += "<p class=\"filter\"><input type=\"search\" class=\"filter\" data-table=\"" + escape(table.id) +
           "\" placeholder=\"Filter rows: words they contain\" aria-label=\"filter rows\"> <span "
           "class=\"filter-count\" data-table=\"" +
           escape(table.id) + "\">" + std::to_string(row_count(table)) + " rows</span></p>\n";
    out += "<div class=\"scroll\"><table class=\"" + escape(table.css_class) + "\" id=\"" + escape(table.id) +
           "\"><thead>" + table.head + "</thead>\n";
    for (const auto& group : table.groups) {
        out += "<tbody data-group=\"" + escape(group.label) + "\">";
        if (!group.label.empty()) {
            out += "<tr class=\"group\"><th colspan=\"" + std::to_string(table.columns) + "\">" +
                   escape(group.label) + " <span class=\"count\">" + std::to_string(counted_rows(group)) +
                   "</span></th></tr>";
        }
        out += "\n";
        for (const auto& row : group.rows) out += row + "\n";
        out += "</tbody>\n";
    }
    return out + "</table></div></details>\n";
}

std::string Plots::add(Json spec, std::string_view kind, std::string_view size,
                       const std::string& extra_attributes) {
    const std::string id = spec["id"].get<std::string>();
    spec["kind"] = std::string(kind);
    specs_.push_back(std::move(spec));
    return "<div class=\"plot " + std::string(size) + "\"><canvas id=\"" + escape(id) + "\" data-plot=\"" +
           escape(kind) + "\"" + extra_attributes + "></canvas></div>";
}

Json axis_json(const std::string& label, bool log) {
    return Json{{"label", label}, {"log", log}};
}

}  // namespace asb::report::html
