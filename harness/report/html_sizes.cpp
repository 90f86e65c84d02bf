// report.html's sizes: compaction ratios and update/rebuild ratios grouped per case, and the
// structure-size table. Many-part cases (perf.small_blases_256) are one summary row (min, median,
// max) with their parts folded into a <details> table.
#include <algorithm>
#include <set>

#include "io/text_format.hpp"
#include "report/detail.hpp"
#include "report/html_parts.hpp"

namespace asb::report::html {
namespace {

const result::BuildRecord* find_build(const CaseResult* case_result, const std::string& structure,
                                      const std::string& operation) {
    if (!case_result) return nullptr;
    for (const auto& build : case_result->builds) {
        if (build.structure == structure && build.operation == operation) return &build;
    }
    return nullptr;
}

// Compacted size / original size by structure: the case's metrics, else its build records.
std::map<std::string, double> compaction_ratios(const CaseResult& case_result) {
    std::map<std::string, double> ratios;
    for (const auto& [key, value] : case_result.metrics) {
        if (starts_with(key, "compaction_ratio:") && key.size() > 17) ratios[key.substr(17)] = value;
    }
    if (!ratios.empty()) return ratios;
    for (const auto& build : case_result.builds) {
        if (build.compacted_size && build.acceleration_structure_size > 0)
            ratios[build.structure] = static_cast<double>(*build.compacted_size) /
                                      static_cast<double>(build.acceleration_structure_size);
    }
    return ratios;
}

std::string ratio_range(std::vector<double> values) {
    if (values.empty()) return "<td class=\"absent\">-</td>";
    std::sort(values.begin(), values.end());
    if (values.size() == 1) return "<td class=\"num\">" + detail::format_ratio(values.front()) + "</td>";
    return "<td class=\"num\">" + detail::format_ratio(values.front()) + " / " +
           detail::format_ratio(median_of(values)) + " / " + detail::format_ratio(values.back()) +
           " <span class=\"dim\">min / median / max of " + std::to_string(values.size()) + "</span></td>";
}

std::string compacted_sizes(const CaseResult* case_result, const std::vector<std::string>& structures) {
    uint64_t original = 0, compacted = 0;
    std::size_t found = 0;
    for (const auto& structure : structures) {
        const auto* compact = find_build(case_result, structure, "compact");
        if (!compact || !compact->compacted_size) continue;
        original += compact->acceleration_structure_size;
        compacted += *compact->compacted_size;
        ++found;
    }
    if (found == 0) return "<td class=\"absent\">-</td>";
    return "<td class=\"num\">" + escape(io::format_bytes(original)) + " \xE2\x86\x92 " +
           escape(io::format_bytes(compacted)) + (found > 1 ? " <span class=\"dim\">in all</span>" : "") +
           "</td>";
}

std::string compaction_row(const PageRuns& page, const std::string& case_name, const Family& family,
                           const std::vector<std::map<std::string, double>>& ratios) {
    std::string cells;
    for (std::size_t r = 0; r < page.runs.size(); ++r) {
        std::vector<double> values;
        for (const auto& structure : family.members) {
            const auto found = ratios[r].find(structure);
            if (found != ratios[r].end()) values.push_back(found->second);
        }
        cells += ratio_range(values) + compacted_sizes(find_case(page.runs[r], case_name), family.members);
    }
    return "<tr" + std::string(family.many() ? " class=\"family\"" : "") + "><td>" + escape(family.label) +
           (family.many() ? " <span class=\"dim\">(" + std::to_string(family.members.size()) + ")</span>"
                          : "") +
           "</td>" + cells + "</tr>";
}

std::string compaction_table(const PageRuns& page) {
    LongTable table;
    table.id = "compaction-table";
    table.css_class = "compaction";
    table.open = true;
    table.columns = 1 + 2 * page.runs.size();
    table.head = "<tr><th rowspan=\"2\">Structure</th>";
    for (const auto& label : page.labels) table.head += "<th colspan=\"2\">" + escape(label) + "</th>";
    table.head += "</tr><tr>";
    for (std::size_t r = 0; r < page.runs.size(); ++r)
        table.head += "<th>Compacted / original</th><th>Size</th>";
    table.head += "</tr>";
    for (const auto& case_name : page.case_names) {
        std::vector<std::map<std::string, double>> ratios;
        std::set<std::string> structures;
        for (const auto& run : page.runs) {
            const CaseResult* case_result = find_case(run, case_name);
            ratios.push_back(case_result ? compaction_ratios(*case_result) : std::map<std::string, double>{});
            for (const auto& [structure, ratio] : ratios.back()) structures.insert(structure);
        }
        if (structures.empty()) continue;
        TableGroup group{case_name, {}};
        for (const auto& family : families({structures.begin(), structures.end()})) {
            group.rows.push_back(compaction_row(page, case_name, family, ratios));
            if (!family.many()) continue;
            std::string parts;
            for (const auto& structure : family.members)
                parts += compaction_row(page, case_name, Family{structure, {structure}}, ratios);
            group.rows.push_back("<tr class=\"parts\"><td colspan=\"" + std::to_string(table.columns) +
                                 "\"><details><summary>" + std::to_string(family.members.size()) +
                                 " structures</summary><table class=\"parts\">" + parts +
                                 "</table></details></td></tr>");
        }
        table.groups.push_back(std::move(group));
    }
    if (table.groups.empty()) return "<p>No structure was compacted in these runs.</p>\n";
    table.summary = "Compaction: " + std::to_string(table.groups.size()) + " cases";
    return long_table(table);
}

// update_over_rebuild:<structure>#<update> by structure.
std::map<std::string, std::vector<double>> update_ratios(const CaseResult& case_result) {
    std::map<std::string, std::vector<double>> out;
    for (const auto& [key, value] : case_result.metrics) {
        if (!starts_with(key, "update_over_rebuild:") || key.size() <= 20) continue;
        const std::string name = key.substr(20);
        out[name.substr(0, name.find('#'))].push_back(value);
    }
    return out;
}

std::string updates_table(const PageRuns& page) {
    LongTable table;
    table.id = "updates-table";
    table.css_class = "updates";
    table.open = true;
    table.columns = 1 + page.runs.size();
    table.head = "<tr><th>Structure</th>";
    for (const auto& label : page.labels) table.head += "<th>" + escape(label) + "</th>";
    table.head += "</tr>";
    for (const auto& case_name : page.case_names) {
        std::vector<std::map<std::string, std::vector<double>>> per_run;
        std::set<std::string> structures;
        for (const auto& run : page.runs) {
            const CaseResult* case_result = find_case(run, case_name);
            per_run.push_back(case_result ? update_ratios(*case_result)
                                          : std::map<std::string, std::vector<double>>{});
            for (const auto& [structure, values] : per_run.back()) structures.insert(structure);
        }
        if (structures.empty()) continue;
        TableGroup group{case_name, {}};
        for (const auto& structure : structures) {
            std::string row = "<tr><td>" + escape(structure) + "</td>";
            for (const auto& ratios : per_run) {
                const auto found = ratios.find(structure);
                row += found == ratios.end() ? std::string("<td class=\"absent\">-</td>")
                                             : ratio_range(found->second);
            }
            group.rows.push_back(row + "</tr>");
        }
        table.groups.push_back(std::move(group));
    }
    if (table.groups.empty()) return {};
    table.summary = "Update time / rebuild time: " + std::to_string(table.groups.size()) + " cases";
    return long_table(table);
}

constexpr std::size_t size_cells = 6;  // primitives, size, B/primitive, build scratch, compacted, serialized

// Bytes per primitive belong to the build: an update or a compaction of the structure has its own size.
std::optional<double> bytes_per_primitive(const CaseResult& case_result, const std::string& structure,
                                          const std::string& operation) {
    if (operation != "build" && operation != "batched_build") return std::nullopt;
    const auto found = case_result.metrics.find("bytes_per_primitive:" + structure);
    if (found == case_result.metrics.end()) return std::nullopt;
    return found->second;
}

std::string bytes_or_dash(const std::optional<uint64_t>& bytes) {
    return bytes ? escape(io::format_bytes(*bytes)) : std::string("-");
}

std::string size_cells_of(const CaseResult* case_result, const std::string& structure,
                          const std::string& operation) {
    const auto* build = find_build(case_result, structure, operation);
    if (!build) return "<td class=\"absent\" colspan=\"" + std::to_string(size_cells) + "\">-</td>";
    const auto per_primitive = bytes_per_primitive(*case_result, structure, operation);
    return "<td class=\"num\">" + std::to_string(build->primitive_count) + "</td><td class=\"num\">" +
           escape(io::format_bytes(build->acceleration_structure_size)) + "</td><td class=\"num\">" +
           (per_primitive ? detail::format_double("%.4g", *per_primitive) : std::string("-")) +
           "</td><td class=\"num\">" + escape(io::format_bytes(build->build_scratch_size)) +
           "</td><td class=\"num\">" + bytes_or_dash(build->compacted_size) + "</td><td class=\"num\">" +
           bytes_or_dash(build->serialized_size) + "</td>";
}

// A family's sizes on one run as ranges.
std::string family_size_cells(const CaseResult* case_result, const Family& family,
                              const std::string& operation) {
    std::vector<double> primitives, sizes, per_primitive;
    for (const auto& structure : family.members) {
        const auto* build = find_build(case_result, structure, operation);
        if (!build) continue;
        primitives.push_back(static_cast<double>(build->primitive_count));
        sizes.push_back(static_cast<double>(build->acceleration_structure_size));
        if (const auto bytes = bytes_per_primitive(*case_result, structure, operation))
            per_primitive.push_back(*bytes);
    }
    if (sizes.empty()) return "<td class=\"absent\" colspan=\"" + std::to_string(size_cells) + "\">-</td>";
    auto range = [](const std::vector<double>& values, auto format) {
        if (values.empty()) return std::string("-");
        const auto [low, high] = std::minmax_element(values.begin(), values.end());
        return *low == *high ? format(*low) : format(*low) + " \xE2\x80\x93 " + format(*high);
    };
    auto bytes = [](double v) { return io::format_bytes(static_cast<uint64_t>(v)); };
    auto count = [](double v) { return detail::format_double("%.0f", v); };
    auto plain = [](double v) { return detail::format_double("%.4g", v); };
    return "<td class=\"num\">" + escape(range(primitives, count)) + "</td><td class=\"num\">" +
           escape(range(sizes, bytes)) + "</td><td class=\"num\">" + escape(range(per_primitive, plain)) +
           "</td><td colspan=\"3\" class=\"dim\">" + std::to_string(sizes.size()) + " structures</td>";
}

std::vector<std::string> size_rows(const PageRuns& page, const std::string& case_name, const Family& family,
                                   const std::string& operation, std::size_t columns) {
    std::string cells;
    for (const auto& run : page.runs) {
        const CaseResult* case_result = find_case(run, case_name);
        cells += family.many() ? family_size_cells(case_result, family, operation)
                               : size_cells_of(case_result, family.members.front(), operation);
    }
    const std::string head = "<td>" + escape(case_name) + "</td><td>" + escape(family.label) + "</td><td>" +
                             escape(operation) + "</td>";
    std::vector<std::string> rows{"<tr" + std::string(family.many() ? " class=\"family\"" : "") + ">" + head +
                                  cells + "</tr>"};
    if (!family.many()) return rows;
    std::string parts;
    for (const auto& structure : family.members) {
        parts += "<tr><td>" + escape(structure) + "</td>";
        for (const auto& run : page.runs)
            parts += size_cells_of(find_case(run, case_name), structure, operation);
        parts += "</tr>";
    }
    rows.push_back("<tr class=\"parts\"><td colspan=\"" + std::to_string(columns) + "\"><details><summary>" +
                   std::to_string(family.members.size()) + " structures, " + escape(operation) +
                   "</summary><table class=\"parts\">" + parts + "</table></details></td></tr>");
    return rows;
}

std::string structure_sizes_table(const PageRuns& page) {
    LongTable table;
    table.id = "sizes-table";
    table.css_class = "sizes";
    table.columns = 3 + size_cells * page.runs.size();
    table.head =
        "<tr><th rowspan=\"2\">Case</th><th rowspan=\"2\">Structure</th><th rowspan=\"2\">Operation</th>";
    for (const auto& label : page.labels)
        table.head += "<th colspan=\"" + std::to_string(size_cells) + "\">" + escape(label) + "</th>";
    table.head += "</tr><tr>";
    for (std::size_t r = 0; r < page.runs.size(); ++r)
        table.head +=
            "<th>Primitives</th><th>Size</th><th>B/primitive</th><th>Build scratch</th><th>Compacted</th>"
            "<th>Serialized</th>";
    table.head += "</tr>";
    for (const auto& [tier, case_names] : page.tiers) {
        TableGroup group{tier, {}};
        for (const auto& case_name : case_names) {
            // (operation, structures) in the order first seen over the runs.
            std::vector<std::pair<std::string, std::vector<std::string>>> by_operation;
            for (const auto& run : page.runs) {
                const CaseResult* case_result = find_case(run, case_name);
                if (!case_result) continue;
                for (const auto& build : case_result->builds) {
                    auto found =
                        std::find_if(by_operation.begin(), by_operation.end(),
                                     [&](const auto& entry) { return entry.first == build.operation; });
                    if (found == by_operation.end())
                        found = by_operation.insert(by_operation.end(), {build.operation, {}});
                    if (std::find(found->second.begin(), found->second.end(), build.structure) ==
                        found->second.end())
                        found->second.push_back(build.structure);
                }
            }
            for (const auto& [operation, structures] : by_operation) {
                for (const auto& family : families(structures))
                    for (auto& row : size_rows(page, case_name, family, operation, table.columns))
                        group.rows.push_back(std::move(row));
            }
        }
        if (!group.rows.empty()) table.groups.push_back(std::move(group));
    }
    if (table.groups.empty()) return "<p>No structure was built in these runs.</p>\n";
    table.summary = "Structure sizes: " + std::to_string(row_count(table)) + " rows";
    return long_table(table);
}

}  // namespace

std::string sizes_section(const PageRuns& page) {
    std::string out = "<section id=\"sizes\"><h2>Compaction, updates and sizes</h2>\n";
    out += compaction_table(page);
    out += updates_table(page);
    out += structure_sizes_table(page);
    return out + "</section>\n";
}

}  // namespace asb::report::html
