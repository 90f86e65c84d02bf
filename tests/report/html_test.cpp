#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using result::Verdict;
using testing::make_case;
using testing::make_full_run;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

std::size_t occurrences(const std::string& text, const std::string& part) {
    std::size_t count = 0;
    for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++count;
    return count;
}

// The text of <section id="id"> up to its end.
std::string section(const std::string& html, const std::string& id) {
    const auto start = html.find("<section id=\"" + id + "\"");
    if (start == std::string::npos) return {};
    return html.substr(start, html.find("</section>", start) - start);
}

// The <details> box of a long table, up to its end.
std::string long_table(const std::string& html, const std::string& id) {
    auto start = html.find("<details class=\"long\" id=\"" + id + "-box\"");
    if (start == std::string::npos) start = html.find("<details class=\"long\" open id=\"" + id + "-box\"");
    if (start == std::string::npos) return {};
    return html.substr(start, html.find("</table></div></details>", start) - start);
}

measure::TimingStats timing(double median, std::size_t samples = 5) {
    measure::TimingStats stats;
    stats.samples.assign(samples, median);
    stats.method.kind = "steady";
    stats.method.repetitions_per_submission = 4;
    stats.method.submissions = 8;
    stats.median = median;
    stats.ci_low = median * 0.98;
    stats.ci_high = median * 1.03;
    stats.relative_error = 0.025;
    return stats;
}

result::CaseResult stress_point(const std::string& series, double x, double t_error) {
    char name[64];
    std::snprintf(name, sizeof name, "stress.%s_%g", series.c_str(), x);
    auto case_result = make_case(name, "stress", Verdict::passed);
    char x_text[32];
    std::snprintf(x_text, sizeof x_text, "%.9g", x);
    const std::string key = "stress:" + series + "/";
    case_result.metrics[key + "t_error_max_ulps:" + x_text] = t_error;
    case_result.metrics[key + "failures:" + x_text] = 0;
    return case_result;
}

// A fake Chart.js in a temporary file, so the test knows exactly what must be inlined.
class HtmlReport : public ::testing::Test {
  protected:
    void SetUp() override {
        folder_ = std::filesystem::temp_directory_path() /
                  ("asb_report_html_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                   "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::create_directories(folder_);
        options_.chartjs_path = folder_ / "chart.umd.min.js";
        std::ofstream(options_.chartjs_path) << fake_chartjs;
    }
    void TearDown() override { std::filesystem::remove_all(folder_); }

    static std::vector<result::RunResult> two_runs() {
        auto lavapipe = make_full_run();
        auto gpu = make_full_run();
        gpu.run_id = "20240501-130000-nvidia";
        gpu.device.name = "NVIDIA H100";
        gpu.device.baseline_key = "nvidia-h100-555.1";
        gpu.complete = true;
        gpu.cases[1].verdict = Verdict::passed;
        gpu.cases[1].metrics["trace_rays_per_second:b0"] = 4e9;
        gpu.cases[1].timings["blas_build:mesh"].median = 0.001;
        gpu.cases.push_back(make_case("gpu_only", "full", Verdict::passed));
        return {lavapipe, gpu};
    }

    // The parsed content of <script type="application/json" id="asbench-data">.
    static nlohmann::json data_block(const std::string& html) {
        const std::string open = "<script type=\"application/json\" id=\"asbench-data\">";
        const auto start = html.find(open);
        if (start == std::string::npos) throw std::runtime_error("no data block");
        const auto end = html.find("</script>", start);
        return nlohmann::json::parse(html.substr(start + open.size(), end - start - open.size()));
    }

    static std::map<std::string, nlohmann::json> plots_by_id(const std::string& html) {
        std::map<std::string, nlohmann::json> plots;
        const auto data = data_block(html);
        for (const auto& plot : data["plots"]) plots[plot["id"]] = plot;
        return plots;
    }

    static constexpr const char* fake_chartjs =
        "/* fake chart.js for asbench tests */ window.Chart = function () {}; var s = '</script>';";
    std::filesystem::path folder_;
    HtmlOptions options_;
};

TEST_F(HtmlReport, DataBlockDescribesEveryCanvas) {
    auto runs = two_runs();
    runs.resize(1);
    const auto html = report_html(runs, options_);
    std::set<std::string> plot_ids;
    const auto data = data_block(html);
    for (const auto& plot : data["plots"]) plot_ids.insert(plot["id"].get<std::string>());
    // Keys without a statistic ("stress:offset:<x>") are the statistic "value".
    const std::set<std::string> expected = {"plot-build-time", "plot-trace-rate", "plot-stress-offset-value"};
    EXPECT_EQ(plot_ids, expected);
    const std::regex canvas(R"re(<canvas id="([^"]+)" data-plot="[a-z-]+")re");
    std::set<std::string> canvas_ids;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), canvas); it != std::sregex_iterator();
         ++it) {
        EXPECT_TRUE(canvas_ids.insert((*it)[1]).second) << "duplicate canvas " << (*it)[1];
    }
    EXPECT_EQ(canvas_ids, expected);
    EXPECT_EQ(occurrences(html, "<canvas"), expected.size());
    EXPECT_EQ(data["schema"], "asbench-report-data-2");
}

TEST_F(HtmlReport, TimingPlotsCarryTheIntervalsOfTheirPoints) {
    auto run = make_full_run();
    // A timing of one sample has no interval: it is neither plotted nor in the timing table.
    run.cases[1].timings["trace:single"] = timing(0.5, 1);
    run.cases[1].metrics["trace_rays_per_second:single"] = 100;
    const auto html = report_html({run}, options_);
    auto plots = plots_by_id(html);
    const auto& build = plots["plot-build-time"];
    EXPECT_TRUE(build["x"]["log"]);
    EXPECT_TRUE(build["y"]["log"]);
    ASSERT_EQ(build["datasets"][0]["points"].size(), 1u);  // the TLAS was measured once: no interval
    const auto& point = build["datasets"][0]["points"][0];
    EXPECT_EQ(point["x"], 5e9);
    EXPECT_EQ(point["y"], 0.004);
    EXPECT_DOUBLE_EQ(point["low"].get<double>(), 0.004 * 0.995);
    EXPECT_DOUBLE_EQ(point["high"].get<double>(), 0.004 * 1.005);
    EXPECT_EQ(point["name"], "basic_triangles / blas_build:mesh");

    const auto& trace = plots["plot-trace-rate"];
    EXPECT_EQ(trace["labels"], nlohmann::json::array({"basic_triangles / b0"}));
    const auto& bar = trace["datasets"][0]["points"][0];
    EXPECT_EQ(bar["y"], 512000.0);
    // rays / time: the interval's slow end gives the low rate.
    EXPECT_DOUBLE_EQ(bar["low"].get<double>(), 512000.0 / 1.005);
    EXPECT_DOUBLE_EQ(bar["high"].get<double>(), 512000.0 / 0.995);
    EXPECT_TRUE(contains(html, "id=\"plot-build-time\" data-plot=\"build-time\" data-timing-plot=\"true\""));
    EXPECT_FALSE(contains(section(html, "timings"), "trace:single"));
    EXPECT_TRUE(contains(section(html, "timings"), "1 timings are single measurements"));
}

TEST_F(HtmlReport, TimingTableGivesMethodDerivedRatesAndTheRatioBetweenRuns) {
    const auto html = report_html(two_runs(), options_);
    const auto table = long_table(html, "timings-table");
    ASSERT_FALSE(table.empty());
    EXPECT_TRUE(contains(html, "<details class=\"long\" open id=\"timings-table-box\""));  // not folded away
    const auto start = table.find("<tr data-timing=\"blas_build:mesh\">");
    ASSERT_NE(start, std::string::npos);
    const auto row = table.substr(start, table.find("</tr>", start) - start);
    EXPECT_TRUE(contains(row, "<td class=\"num\">4 ms</td>"));
    EXPECT_TRUE(contains(row, "3.98 \xE2\x80\x93 4.02 ms"));  // one unit for both ends
    EXPECT_TRUE(contains(row, "<td class=\"num\">5</td>"));   // samples
    EXPECT_TRUE(contains(row,
                         "2.5 M triangles/s<br>62.91 B/primitive<br>0.6667 compaction ratio<br>0.35 "
                         "update/rebuild"));
    // The same method on both runs: said once.
    EXPECT_EQ(occurrences(row, "steady, 5 per submission \xC3\x97 1; warm-up 6 rep. (24 ms), settled"), 1u);
    EXPECT_TRUE(contains(row, "<td class=\"num ratio\">0.25</td>"));  // 1 ms on the GPU against 4 ms
    EXPECT_TRUE(contains(table, "Ratio 2 / 1"));
    EXPECT_TRUE(
        contains(html, "Ratio 2 / 1: the median on nvidia-h100-555.1 over the median on llvmpipe-25.0.1"));
}

TEST_F(HtmlReport, StressSeriesAreAChartPerStatisticWithACurvePerRun) {
    result::RunResult lavapipe, gpu;
    lavapipe.run_id = "a";
    lavapipe.device.baseline_key = "lavapipe-1";
    gpu.run_id = "b";
    gpu.device.baseline_key = "gpu-2";
    for (double x : {1e5, 1.0, 10.0, 1e3, 100.0, 1e4})
        lavapipe.cases.push_back(stress_point("offset", x, x / 10));
    for (double x : {1.0, 10.0, 100.0, 1e3, 1e4}) gpu.cases.push_back(stress_point("offset", x, 1));
    lavapipe.cases.push_back(stress_point("edge_on", 1, 3));
    const auto html = report_html({lavapipe, gpu}, options_);
    auto plots = plots_by_id(html);
    ASSERT_TRUE(plots.count("plot-stress-offset-t_error_max_ulps"));
    const auto& chart = plots["plot-stress-offset-t_error_max_ulps"];
    EXPECT_TRUE(chart["line"]);
    EXPECT_TRUE(chart["x"]["log"]);  // 1 to 1e5: five decades
    ASSERT_EQ(chart["datasets"].size(), 2u);
    EXPECT_EQ(chart["datasets"][0]["label"], "lavapipe-1");
    EXPECT_EQ(chart["datasets"][1]["label"], "gpu-2");
    const auto& points = chart["datasets"][0]["points"];
    ASSERT_EQ(points.size(), 6u);  // one per case, sorted by x
    for (std::size_t i = 0; i + 1 < points.size(); ++i) EXPECT_LT(points[i]["x"], points[i + 1]["x"]);
    EXPECT_EQ(points[3]["y"], 100.0);
    EXPECT_EQ(points[3]["name"], "stress.offset_1000");
    EXPECT_EQ(chart["datasets"][1]["points"].size(), 5u);
    // failures are zero everywhere: said in words, not drawn; edge_on has one x: a table row.
    EXPECT_FALSE(plots.count("plot-stress-offset-failures"));
    EXPECT_FALSE(plots.count("plot-stress-edge_on-t_error_max_ulps"));
    const auto stress = section(html, "stress");
    EXPECT_TRUE(contains(stress, "Zero at every point on every run: failures."));
    EXPECT_TRUE(contains(stress, "6 points, x from 1 to 100000 (log axis)"));
    EXPECT_TRUE(
        contains(stress, "<tr><td>edge_on</td><td>1</td><td>stress.edge_on_1</td><td>t_error_max_ulps 3"));
    EXPECT_EQ(occurrences(html, "data-plot=\"stress\""), 1u);
}

TEST_F(HtmlReport, StressStatisticsPerApiAreSideBySideAndNotCharted) {
    result::RunResult run;
    run.run_id = "a";
    run.device.baseline_key = "lavapipe-1";
    for (double x : {1.0, 10.0}) {
        auto point = stress_point("offset", x, 2);
        point.metrics["stress:offset/failures@pipeline:" + std::to_string(static_cast<int>(x))] = 0;
        point.metrics["stress:offset/failures@ray_query:" + std::to_string(static_cast<int>(x))] = 3 * x;
        point.metrics["stress:offset/t_error_max_ulps@ray_query:" + std::to_string(static_cast<int>(x))] = 5;
        run.cases.push_back(point);
    }
    run.cases.push_back(stress_point("edge_on", 1, 3));  // one API only: no per-API row
    const auto html = report_html({run}, options_);
    const auto plots = plots_by_id(html);
    for (const auto& [id, plot] : plots) EXPECT_EQ(id.find('@'), std::string::npos) << id;
    const auto stress = section(html, "stress");
    EXPECT_TRUE(contains(stress, "<th>pipeline</th><th>ray_query</th>")) << stress;
    EXPECT_TRUE(contains(stress, "<td>stress.offset_10</td><td>failures 0<br>watertight 0<br>t max 0 ulps<br>bary max 0</td>"
                                 "<td>failures 30<br>watertight 0<br>t max 5 ulps<br>bary max 0</td>"))
        << stress;
    EXPECT_FALSE(contains(stress, "<td>stress.edge_on_1</td><td>failures"));
}

TEST_F(HtmlReport, FirstScreenHasCountsThenFailuresAndRegressionsThenWarnings) {
    auto run = make_full_run();
    run.complete = true;
    auto regressed = make_case("slow_trace", "perf", Verdict::regressed);
    result::MetricChange change;
    change.metric = "trace:ortho_1m";
    change.against = "baseline lavapipe-25.0.7 (3 runs)";
    change.model = "run-to-run noise";
    change.relative_change = 0.352;
    change.ci_low = 0.201;
    change.ci_high = 0.51;
    change.p_value = 0.0012;
    change.threshold = 0.05;
    regressed.changes = {change};
    auto warned = make_case("leaky_fan", "stress", Verdict::warned);
    compare::BatchVerdict batch;
    batch.warnings = 1126;
    batch.warnings_by_rule = {{"R2.1 watertightness", 1126}};
    warned.batches = {batch};
    run.cases[1].reason = "2 mismatch(es); first: b0 ray 12 closest_hit.primitive_id";
    run.cases.push_back(regressed);
    run.cases.push_back(warned);
    run.cases.push_back(
        make_case("known_bug", "quick", Verdict::expected_failure, "the driver drops NaN boxes"));
    const auto html = report_html({run}, options_);

    const auto counts_at = html.find("<table class=\"counts\" id=\"verdict-counts\">");
    const auto problems_at = html.find("<section id=\"problems\">");
    const auto warnings_at = html.find("<section id=\"warnings\">");
    const auto timings_at = html.find("<section id=\"timings\">");
    ASSERT_NE(counts_at, std::string::npos);
    EXPECT_LT(counts_at, problems_at);
    EXPECT_LT(problems_at, warnings_at);
    EXPECT_LT(warnings_at, timings_at);

    const auto counts = html.substr(counts_at, html.find("</table>", counts_at) - counts_at);
    // Worst first; only verdicts that occur.
    EXPECT_TRUE(contains(counts,
                         "<th>failed</th><th>regressed</th><th>warned</th><th>expected_failure</th>"
                         "<th>skipped</th><th>passed</th><th>cases</th>"));
    EXPECT_TRUE(contains(counts, "<td data-verdict=\"failed\" class=\"count v-failed\">1</td>"));
    EXPECT_TRUE(contains(counts, "<td data-verdict=\"warned\" class=\"count v-warned\">1</td>"));
    EXPECT_TRUE(contains(counts, "<td class=\"count\">6</td>"));

    const auto problems = section(html, "problems");
    EXPECT_TRUE(contains(problems, "Failed or regressed: 2"));
    // The reason without its "first:" tail, then the first failure (not the warning) and its reproducer.
    EXPECT_TRUE(contains(problems, ">2 mismatch(es)</div>"));
    EXPECT_TRUE(contains(problems,
                         "First mismatch: <code>batch b0 ray 12 closest_hit.primitive_id [R5.5 closest "
                         "hit]: expected t in [1.0, 1.0000002] &lt;within 4 ulps&gt;"));
    EXPECT_TRUE(
        contains(problems, "Reproduce: <code>origin (0, 0, -1) direction (0, 0, 1) tmin 0 tmax 1e30"));
    EXPECT_TRUE(contains(problems, "Validation: <code>VUID-vkCmdTraceRaysKHR-None-02699"));
    EXPECT_TRUE(contains(problems,
                         "<li>trace:ortho_1m +35.2% (99% interval +20.1% to +51.0%, p = 0.0012, "
                         "threshold 5%, run-to-run noise) against baseline lavapipe-25.0.7 (3 runs)</li>"));
    EXPECT_TRUE(contains(problems, "<span class=\"badge v-regressed\">regressed</span> <b>slow_trace</b>"));

    const auto warnings = section(html, "warnings");
    EXPECT_TRUE(contains(warnings, "Warned: 1"));
    EXPECT_TRUE(contains(warnings,
                         "<td>leaky_fan</td><td><span class=\"badge v-warned\">warned</span></td><td>R2.1 "
                         "watertightness <b>1126</b></td>"));
    EXPECT_TRUE(contains(html, "Expected failures and skipped cases: 2"));
    EXPECT_TRUE(contains(html, "<b>known_bug</b>: the driver drops NaN boxes"));
}

TEST_F(HtmlReport, ManyFailuresFoldAllButTheFirstFew) {
    result::RunResult run;
    for (int i = 0; i < 9; ++i)
        run.cases.push_back(make_case("broken_" + std::to_string(i), "quick", Verdict::failed));
    const auto problems = section(report_html({run}, options_), "problems");
    EXPECT_EQ(occurrences(problems, "<div class=\"problem"), 9u);
    // Four in full leave the warned cases on the first screen too.
    const auto folded =
        problems.find("<details class=\"more\"><summary>5 more failed or regressed</summary>");
    ASSERT_NE(folded, std::string::npos);
    EXPECT_EQ(occurrences(problems.substr(folded), "<div class=\"problem"), 5u);
}

TEST_F(HtmlReport, ManyPartCasesAreOneSummaryRowWithTheirPartsFolded) {
    result::RunResult run;
    run.run_id = "parts";
    auto parts = make_case("perf.small_blases_20", "perf", Verdict::passed);
    for (int i = 0; i < 20; ++i) {
        char name[16];
        std::snprintf(name, sizeof name, "part%02d", i);
        result::BuildRecord build;
        build.structure = name;
        build.operation = "build";
        build.primitive_count = 320;
        build.acceleration_structure_size = 1000;
        auto compact = build;
        compact.operation = "compact";
        compact.compacted_size = 500 + 10 * i;
        parts.builds.push_back(build);
        parts.builds.push_back(compact);
        parts.metrics[std::string("compaction_ratio:") + name] = 0.5 + 0.01 * i;
        parts.metrics[std::string("bytes_per_primitive:") + name] = 3.125;
        parts.timings[std::string("blas_build:") + name] = timing(1e-5 * (1 + i));
    }
    run.cases.push_back(parts);
    const auto html = report_html({run}, options_);

    const auto compaction = long_table(html, "compaction-table");
    EXPECT_TRUE(
        contains(compaction, "<tr class=\"family\"><td>part00 \xE2\x80\xA6 part19 <span class=\"dim\">(20)"));
    EXPECT_TRUE(
        contains(compaction, "0.500 / 0.595 / 0.690 <span class=\"dim\">min / median / max of 20</span>"));
    EXPECT_TRUE(contains(compaction, "19.5 KiB \xE2\x86\x92 11.6 KiB"));
    EXPECT_TRUE(contains(compaction, "<details><summary>20 structures</summary>"));
    EXPECT_EQ(occurrences(compaction, "<tr><td>part"), 20u);  // each part once, inside the <details>

    const auto timings = long_table(html, "timings-table");
    EXPECT_TRUE(
        contains(timings, "<tr class=\"family\" data-timing=\"blas_build:part00 \xE2\x80\xA6 part19\">"));
    EXPECT_TRUE(contains(timings, "105 \xC2\xB5s <span class=\"dim\">median of 20</span>"));
    EXPECT_TRUE(contains(timings, "<details><summary>20 timings, one per part</summary>"));
    EXPECT_EQ(occurrences(timings, "<tr data-timing=\"blas_build:part"), 20u);

    const auto sizes = long_table(html, "sizes-table");
    EXPECT_TRUE(
        contains(sizes, "<td>perf.small_blases_20</td><td>part00 \xE2\x80\xA6 part19</td><td>build</td>"));
    EXPECT_TRUE(contains(sizes, "<details><summary>20 structures, compact</summary>"));
    // Bytes per primitive are the build's: the compacted copies have their own size.
    EXPECT_TRUE(contains(sizes,
                         "<td>build</td><td class=\"num\">320</td><td class=\"num\">1000 B</td><td "
                         "class=\"num\">3.125</td>"));
    EXPECT_TRUE(contains(sizes,
                         "<td>compact</td><td class=\"num\">320</td><td class=\"num\">1000 B</td><td "
                         "class=\"num\">-</td>"));
    // Only the summary plots; the build-time plot still has a point (and a bar) per part.
    EXPECT_EQ(plots_by_id(html)["plot-build-time"]["datasets"][0]["points"].size(), 20u);
}

TEST_F(HtmlReport, LongTablesAreCollapsedFilterableAndGroupedByTier) {
    const auto html = report_html(two_runs(), options_);
    for (const std::string id : {"verdicts-table", "coverage-table", "ledger-table", "sizes-table"}) {
        EXPECT_TRUE(contains(html, "<details class=\"long\" id=\"" + id + "-box\">"))
            << id << " is open or absent";
        EXPECT_TRUE(contains(html, "<input type=\"search\" class=\"filter\" data-table=\"" + id + "\""))
            << id;
        EXPECT_TRUE(contains(html, "<div class=\"scroll\"><table class=\"")) << id;
    }
    const auto verdicts = long_table(html, "verdicts-table");
    EXPECT_TRUE(
        contains(verdicts, "<th>Case</th><th>Tier</th><th>llvmpipe-25.0.1</th><th>nvidia-h100-555.1</th>"));
    EXPECT_TRUE(contains(verdicts,
                         "<tbody data-group=\"smoke\"><tr class=\"group\"><th colspan=\"4\">smoke <span "
                         "class=\"count\">2</span></th></tr>"));
    EXPECT_TRUE(contains(verdicts, "<tbody data-group=\"full\">"));
    // The known tiers in their order (quick, full, stress, perf), then any other ("smoke").
    EXPECT_LT(verdicts.find("data-group=\"full\""), verdicts.find("data-group=\"smoke\""));
    // basic_triangles failed on lavapipe and passed on the GPU; gpu_only is absent from the first run.
    EXPECT_TRUE(contains(verdicts,
                         "<tr><td>basic_triangles</td><td>smoke</td><td class=\"verdict v-failed\" "
                         "data-verdict=\"failed\""));
    EXPECT_TRUE(contains(verdicts,
                         "<tr><td>gpu_only</td><td>full</td><td class=\"absent\" data-verdict=\"-\">-</td>"
                         "<td class=\"verdict v-passed\" data-verdict=\"passed\""));
    const auto coverage = long_table(html, "coverage-table");
    // closest_hit is covered by two cases: one row, their verdicts counted per run.
    EXPECT_TRUE(contains(coverage,
                         "<tr><td>closest_hit</td><td class=\"num\">2</td><td><span class=\"badge "
                         "v-failed\">1 failed</span> <span class=\"badge v-skipped\">1 skipped</span></td>"));
    EXPECT_TRUE(contains(coverage,
                         "<details><summary>2 cases</summary>basic_triangles, needs_motion_blur</details>"));
    EXPECT_TRUE(
        contains(long_table(html, "sizes-table"),
                 "<td>basic_triangles</td><td>mesh</td><td>build</td><td class=\"num\">5000000000</td><td "
                 "class=\"num\">3 MiB</td><td class=\"num\">62.91</td><td class=\"num\">512 KiB</td><td "
                 "class=\"num\">2 MiB</td><td class=\"num\">3 MiB</td>"));
    const auto ledger = long_table(html, "ledger-table");
    EXPECT_TRUE(contains(ledger,
                         "<tr><td>basic_triangles</td><td>llvmpipe-25.0.1</td><td class=\"num\">2 / "
                         "1</td>"));
    EXPECT_TRUE(contains(ledger, "serialization: not asked for"));
    // The filter's script works on every table with an input naming it.
    EXPECT_TRUE(contains(html, "document.querySelectorAll('input.filter')"));
    EXPECT_TRUE(contains(html, "class=\"banner\" data-incomplete=\"true\""));  // the first run is incomplete
}

TEST_F(HtmlReport, RunIdentityAndLabels) {
    auto runs = two_runs();
    runs[1].device.baseline_key =
        runs[0].device.baseline_key;  // the same driver twice: run ids tell them apart
    const auto html = report_html(runs, options_);
    const auto identity = section(html, "runs");
    EXPECT_TRUE(
        contains(identity,
                 "<th>llvmpipe-25.0.1 (20240501-120000-llvmpipe)</th><td>llvmpipe (LLVM 15.0.6, 256 "
                 "bits) <span class=\"dim\">Vulkan 1.3.289</span></td><td>llvmpipe 25.0.1 \xC2\xB7 "
                 "Mesa 25.0.1 \xE2\x80\x94 info</td><td>2024-05-01 12:00:00 UTC</td><td>42.1 s</td>"));
    EXPECT_TRUE(contains(identity, "<th>llvmpipe-25.0.1 (20240501-130000-nvidia)</th>"));
    EXPECT_TRUE(
        contains(html,
                 "<title>asbench report: llvmpipe-25.0.1 (20240501-120000-llvmpipe) vs llvmpipe-25.0.1 "
                 "(20240501-130000-nvidia)</title>"));
}

TEST_F(HtmlReport, BaselineChangesListTheInformativeAndCountTheRest) {
    auto run = make_full_run();
    result::BaselineComparison baseline;
    baseline.baseline_key = "llvmpipe-25.0.1";
    baseline.runs = 3;
    baseline.changes = {{"basic_triangles", "verdict_changed", "passed -> failed", true, true},
                        {"aabb_spheres", "timing_insufficient_data", "no timing", false, false},
                        {"needs_motion_blur", "timing_insufficient_data", "no timing", false, false},
                        {"elsewhere", "case_missing", "not run", false, false}};
    run.baseline = baseline;
    const auto html = report_html({run}, options_);
    const auto changes = section(html, "changes");
    EXPECT_TRUE(
        contains(changes, "<tr class=\"regression\"><td>basic_triangles</td><td>verdict_changed</td>"));
    EXPECT_FALSE(contains(changes, "<td>aabb_spheres</td>"));
    EXPECT_TRUE(contains(
        changes, "3 uninformative change(s) not listed (case_missing 1, timing_insufficient_data 2)"));
    EXPECT_TRUE(contains(section(html, "runs"),
                         "baseline llvmpipe-25.0.1 (3 runs): 1 regression(s), 1 change(s) "
                         "listed, 3 uninformative counted"));
}

TEST_F(HtmlReport, AnAbRunShowsBOverAWithIntervalsAsTableAndPlot) {
    auto run = make_full_run();
    result::AbComparison ab;
    ab.a_label = "lavapipe";
    ab.b_label = "lavapipe LP_NUM_THREADS=1";
    ab.a_device = run.device;
    ab.metrics = {{"basic_triangles", "trace:b0", "slower", 1.85, 1.71, 1.99, 0.9912, 48, 0.010, 0.0185},
                  {"basic_triangles", "blas_build:mesh", "same", 1.002, 0.991, 1.013, 0.9905, 48, 0.002, 0.002}};
    run.ab = ab;
    const auto html = report_html({run}, options_);
    const auto ab_html = section(html, "ab");
    ASSERT_FALSE(ab_html.empty());
    EXPECT_TRUE(contains(ab_html, "A: <b>lavapipe</b>"));
    EXPECT_TRUE(contains(ab_html, "B: <b>lavapipe LP_NUM_THREADS=1</b>"));
    EXPECT_TRUE(contains(ab_html, "<tr class=\"regression\"><td>basic_triangles</td><td>trace:b0</td>"));
    EXPECT_TRUE(contains(ab_html, "1.7100 \xE2\x80\x93 1.9900"));
    EXPECT_EQ(occurrences(ab_html, "<tr class=\"regression\">"), 1u);
    const auto plots = plots_by_id(html);
    ASSERT_TRUE(plots.count("plot-ab-0"));
    const auto& points = plots.at("plot-ab-0")["datasets"][0]["points"];
    ASSERT_EQ(points.size(), 2u);
    EXPECT_DOUBLE_EQ(points[0]["low"].get<double>(), 1.71);
    EXPECT_DOUBLE_EQ(points[0]["high"].get<double>(), 1.99);
    EXPECT_TRUE(plots.at("plot-ab-0")["y"]["fit"].get<bool>());
    // Not an A/B run: no section.
    EXPECT_TRUE(section(report_html({make_full_run()}, options_), "ab").empty());
}

TEST_F(HtmlReport, InlinesChartJsAndLoadsNothingFromOutside) {
    const auto html = report_html(two_runs(), options_);
    EXPECT_TRUE(contains(html, "/* fake chart.js for asbench tests */ window.Chart = function () {};"));
    EXPECT_FALSE(contains(html, "var s = '</script>'")) << "an inlined </script> would end the element";
    EXPECT_FALSE(contains(html, "chartjs-missing"));
    const std::regex external(R"re((src|href)\s*=\s*["']?\s*(https?:)?//)re", std::regex::icase);
    EXPECT_FALSE(std::regex_search(html, external));
    EXPECT_FALSE(contains(html, "<link"));
    EXPECT_FALSE(contains(html, "<script src"));
    // Error bars are the page's own plugin, not a library's.
    EXPECT_TRUE(contains(html, "id: 'asbenchErrorBars'"));
    EXPECT_TRUE(contains(html, "afterDatasetsDraw: function (chart)"));
}

TEST_F(HtmlReport, InlinesDebiansChartJsWhenInstalled) {
    std::filesystem::path found;
    for (const auto& candidate : default_chartjs_candidates()) {
        if (std::filesystem::exists(candidate)) {
            found = candidate;
            break;
        }
    }
    if (found.empty()) GTEST_SKIP() << "libjs-chart.js is not installed";
    const auto html = report_html(two_runs(), {});
    EXPECT_TRUE(contains(html, "Chart.js v")) << "the library's banner comment should be inlined";
    EXPECT_GT(html.size(), std::filesystem::file_size(found));
    const std::regex external(R"re((src|href)\s*=\s*["']?\s*(https?:)?//)re", std::regex::icase);
    EXPECT_FALSE(std::regex_search(html, external));
    EXPECT_EQ(data_block(html)["chartjs"], found.string());
}

TEST_F(HtmlReport, WithoutChartJsTheTablesStillRender) {
    HtmlOptions missing;
    missing.chartjs_path = folder_ / "absent.js";
    const auto html = report_html(two_runs(), missing);
    EXPECT_TRUE(contains(html, "id=\"chartjs-missing\""));
    EXPECT_TRUE(contains(html, "libjs-chart.js"));
    EXPECT_TRUE(contains(html, "<table class=\"verdicts\" id=\"verdicts-table\">"));
    EXPECT_TRUE(data_block(html)["chartjs"].is_null());
    EXPECT_TRUE(contains(html, "window.asbenchRendered = rendered;"));
}

TEST_F(HtmlReport, HostileTextIsEscapedEverywhere) {
    auto run = make_full_run();
    run.cases[1].name = "</script><script>alert(1)</script>";
    run.cases[1].reason = "<img src=x onerror=alert(2)>";
    run.cases[1].metrics["stress:<b>evil</b>/t_error_max_ulps:1"] = 1;
    run.cases[1].metrics["stress:<b>evil</b>/t_error_max_ulps:2"] = 2;
    const auto html = report_html({run}, options_);
    EXPECT_FALSE(contains(html, "<script>alert(1)"));
    EXPECT_FALSE(contains(html, "<img src=x"));
    EXPECT_FALSE(contains(html, "<b>evil"));
    EXPECT_TRUE(contains(html, "&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;"));
    EXPECT_TRUE(contains(html, "id=\"plot-stress-_b_evil__b_-t_error_max_ulps\""));
    // The data block still parses and holds the name as it was.
    const auto data = data_block(html);
    EXPECT_EQ(data["runs"][0]["verdicts"].count("</script><script>alert(1)</script>"), 1u);
}

TEST_F(HtmlReport, PlotsWithoutDataShowTextInsteadOfACanvas) {
    result::RunResult run;
    run.run_id = "empty";
    run.cases.push_back(make_case("only", "smoke", Verdict::passed));
    const auto html = report_html({run}, options_);
    EXPECT_EQ(occurrences(html, "<canvas"), 0u);
    EXPECT_TRUE(data_block(html)["plots"].empty());
    EXPECT_TRUE(contains(html, "No timing was repeated in these runs"));
    EXPECT_TRUE(contains(html, "No case failed or regressed."));
    EXPECT_TRUE(contains(html, "No case warned."));
    EXPECT_TRUE(contains(html, "No baseline comparison was made."));
    EXPECT_FALSE(contains(html, "<section id=\"stress\""));
}

}  // namespace
}  // namespace asb::report
