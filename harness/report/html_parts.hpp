// Private to report.html (html_*.cpp): the pieces its sections share. The page is written by
//   html_page.cpp     the page: head, inlined Chart.js, the order of the sections, the data block
//   html_summary.cpp  the first screen: run identity, counts by verdict, failed, regressed, warned
//   html_timings.cpp  the timing table with derived rates, and the timing plots with error bars
//   html_stress.cpp   stress series as curves, one chart per series and statistic
//   html_ab.cpp       an A/B run's ratios of B over A: table and plot with intervals
//   html_sizes.cpp    compaction, update/rebuild and structure sizes, grouped per case
//   html_tables.cpp   the long tables: all verdicts, coverage, ledger, changes against a baseline
//   html_assets.cpp   the page's style and script (error bars, filters)
//   html_text.cpp     escaping, labels, formatting, many-part families, collapsible tables
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "result/run_result.hpp"

namespace asb::report::html {

using Json = nlohmann::ordered_json;
using result::CaseResult;
using result::RunResult;

// ---- text ----

std::string escape(std::string_view text);
// Text placed inside <script>: nothing in it may close the element.
std::string script_safe(std::string text);
// JSON for a <script type="application/json"> block.
std::string json_for_script(const Json& value);
// A finite double for the plots; null for NaN and infinities (Chart.js leaves a gap).
Json plot_number(double value);
bool starts_with(std::string_view text, std::string_view prefix);
std::optional<double> parse_number(const std::string& text);
// A name usable in an id attribute: [A-Za-z0-9_-], others replaced by '_'.
std::string id_part(std::string_view text);

// "33.1 µs", "5.48 ms", "1.23 s".
std::string format_duration(double seconds);
// "5.47 – 5.53 ms": both ends in the unit of the larger.
std::string format_duration_range(double low, double high);
// Median of values (they are copied and sorted); 0 for none.
double median_of(std::vector<double> values);

// ---- the runs as the page shows them ----

struct PageRuns {
    explicit PageRuns(const std::vector<RunResult>& runs);
    const std::vector<RunResult>& runs;
    std::vector<std::string> labels;      // short, unique: column headers and legends
    std::vector<std::string> case_names;  // over all runs, sorted
    // Case names by tier: quick, full, stress, perf, then others by name.
    std::vector<std::pair<std::string, std::vector<std::string>>> tiers;
    bool side_by_side() const { return runs.size() > 1; }
};

const CaseResult* find_case(const RunResult& run, const std::string& name);
// The tier a case has in the first run that holds it.
std::string tier_of(const PageRuns& page, const std::string& case_name);

// ---- verdicts ----

// CSS class of a verdict's colour: "v-failed", ...
std::string verdict_class(result::Verdict verdict);
// A coloured badge with the verdict's name.
std::string verdict_badge(result::Verdict verdict);
// A table cell: the verdict with its detail (warnings, regressions), the reason as tooltip;
// data-verdict holds the bare name. "-" for a case the run does not hold.
std::string verdict_cell(const CaseResult* case_result);
// Warnings of a case over its batches (batch.warnings; files of schema 1 do not name rules).
uint64_t warning_count(const CaseResult& case_result);

// ---- many-part cases ----

// Names with a numeric tail ("part000".."part255") of which at least `min_parts` share a stem
// ("part") form one family; every other name is a family of its own.
struct Family {
    std::string label;                 // "part000 … part255" or the name itself
    std::vector<std::string> members;  // in the order given
    bool many() const { return members.size() > 1; }
};
inline constexpr std::size_t many_parts = 8;
std::vector<Family> families(const std::vector<std::string>& names, std::size_t min_parts = many_parts);

// ---- collapsible, filterable tables ----

struct TableGroup {
    std::string label;              // shown as the group's header row; empty: no header row
    std::vector<std::string> rows;  // complete <tr>…</tr>
};

struct LongTable {
    std::string id;         // of the <table>; the filter names it
    std::string css_class;  // of the <table>
    std::string summary;    // the <summary> text (escaped by the caller)
    std::string head;       // <tr>…</tr> rows of <thead>
    std::size_t columns = 1;
    std::vector<TableGroup> groups;
    bool open = false;  // <details open>
};

// <details> holding a text filter and the table, one <tbody> per group, in a box that scrolls
// sideways instead of cutting off columns.
std::string long_table(const LongTable& table);
std::size_t row_count(const LongTable& table);

// ---- plots ----

// The plots of the page: each adds its spec to the data block and returns its canvas.
class Plots {
  public:
    // size: "wide" (the page's width), "tall" (wide, for long rotated labels) or "small" (a
    // cell of a grid of four).
    std::string add(Json spec, std::string_view kind, std::string_view size,
                    const std::string& extra_attributes = {});
    const Json& specs() const { return specs_; }

  private:
    Json specs_ = Json::array();
};

Json axis_json(const std::string& label, bool log);

// ---- sections ----

std::string summary_section(const PageRuns& page);
std::string timings_section(const PageRuns& page, Plots& plots);
std::string stress_section(const PageRuns& page, Plots& plots);
// Empty unless a run is an A/B run (`asbench compare`).
std::string ab_section(const PageRuns& page, Plots& plots);
std::string sizes_section(const PageRuns& page);
std::string verdicts_table(const PageRuns& page);
std::string coverage_table(const PageRuns& page);
std::string ledger_table(const PageRuns& page);
std::string changes_section(const PageRuns& page);

extern const char* const page_style;
extern const char* const error_bar_script;  // before page_script
extern const char* const page_script;
extern const char* const filter_script;

}  // namespace asb::report::html
