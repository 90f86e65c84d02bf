// The report stage: everything a person or CI reads after a run. Turns result::RunResult into
// results.json (the versioned schema documented in reports/README.md), summary.md, junit.xml and
// one self-contained report.html, and reads results.json back. No JSON library in this header.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "result/run_result.hpp"

namespace asb::report {

// ---- results.json ----

// The whole RunResult as JSON (schema result::results_schema_version). Doubles are written so that
// they read back bit-exact; NaN and infinities are written as the strings "nan", "inf", "-inf".
std::string results_to_json(const result::RunResult& run);

// Reads what results_to_json wrote. Throws std::runtime_error naming file_label and the JSON pointer
// of the offending value when the text is not JSON, a required field is missing or has the wrong
// type, a verdict name is unknown, or schema_version is not result::results_schema_version.
result::RunResult results_from_json(std::string_view text, const std::string& file_label);

// ---- summary.md ----

// A Markdown summary: run identity, verdict counts, a table of case, verdict, key metrics (build
// rate, trace rate, structure size, compaction ratio, timing error reached) and, when the run was
// compared with a baseline (run.baseline), the change against it; then the reasons and first
// mismatches of every case that did not pass, and the informative changes (the others counted).
std::string summary_markdown(const result::RunResult& run);

// ---- junit.xml ----

// JUnit XML: a <testsuite> per tier (in order of first appearance), a <testcase> per case.
// failed, crashed, timed_out, unexpected_pass => <failure> with the reason and first mismatches;
// error => <error>; skipped => <skipped>; passed and expected_failure pass. An incomplete run adds
// a testsuite "asbench.run" holding one <error> testcase "run_complete", so CI cannot read an
// interrupted run as green.
std::string junit_xml(const result::RunResult& run);

// ---- report.html ----

struct HtmlOptions {
    // Chart.js (UMD build) to inline. Empty: look for Debian's libjs-chart.js in its usual places
    // (default_chartjs_candidates()). When no file is found the page still renders its tables and
    // says that the plots need libjs-chart.js.
    std::filesystem::path chartjs_path;
};

// Where the report looks for Chart.js when HtmlOptions::chartjs_path is empty, in order.
std::vector<std::filesystem::path> default_chartjs_candidates();

// One self-contained, offline page comparing `runs` side by side (e.g. lavapipe and a GPU).
// All data lives in <script type="application/json" id="asbench-data">; every plot is a
// <canvas id="plot-..." data-plot="..."> drawn by the page's own script, which sets
// window.asbenchRendered (charts drawn) and window.asbenchErrors (errors caught) when done.
std::string report_html(const std::vector<result::RunResult>& runs, const HtmlOptions& options = {});

// ---- the report folder ----

struct ReportFolderOptions {
    HtmlOptions html;
};

// Writes <reports_dir>/<run_id>/{results.json, summary.md, junit.xml, report.html}, each file
// atomically, then points <reports_dir>/latest at <run_id> (a relative symlink, replaced atomically
// by renaming latest.tmp over it). Returns the run's folder. Throws std::runtime_error when run_id
// cannot name a folder ("", ".", "..", "latest", "latest.tmp", or containing '/' or NUL) or a write
// fails.
std::filesystem::path write_report_folder(const std::filesystem::path& reports_dir,
                                          const result::RunResult& run, const ReportFolderOptions& options = {});

// Points reports_dir/latest at `target` (relative): a fresh symlink renamed over latest.
void point_latest_at(const std::filesystem::path& reports_dir, const std::string& target);
// Writes summary.md, junit.xml, report.html and (last) results.json of `run` into `folder`.
void write_report_files(const std::filesystem::path& folder, const result::RunResult& run,
                        const ReportFolderOptions& options = {});

// ---- merge ----

// Combines shard results of one device into one run: cases concatenated and sorted by name, complete
// only if every shard is. The run_id and started_utc are the earliest shard's; duration spans the
// earliest start to the latest end when every started_utc reads as ISO 8601 UTC, else it is the sum
// of the shards' durations; distinct command lines are joined by newlines. Throws
// std::invalid_argument when there are no shards, two shards hold a case of the same name, the
// device identities differ, or the asbench versions differ.
// Shards that carry a manifest (`--shard K/N`) must be parts of one selection (the same N, case
// count and selection digest) made by one build (the same commit), each part once: a missing part
// makes the merge incomplete, and `notes` (when given) says which parts are missing or unchecked.
result::RunResult merge_runs(const std::vector<result::RunResult>& shards, std::vector<std::string>* notes = nullptr);

}  // namespace asb::report
