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
        gpu.complete = true;
        gpu.cases[1].verdict = Verdict::passed;
        gpu.cases[1].metrics["trace_rays_per_second:b0"] = 4e9;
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

    static constexpr const char* fake_chartjs =
        "/* fake chart.js for asbench tests */ window.Chart = function () {}; var s = '</script>';";
    std::filesystem::path folder_;
    HtmlOptions options_;
};

TEST_F(HtmlReport, DataBlockDescribesEveryCanvas) {
    auto runs = two_runs();
    runs.resize(1);
    result::BaselineComparison baseline;
    baseline.changes = {{"basic_triangles", "verdict", "passed -> failed", true, true}};
    runs.front().baseline = baseline;
    const auto html = report_html(runs, options_);
    const auto data = data_block(html);
    EXPECT_EQ(data["runs"].size(), 1u);
    std::set<std::string> plot_ids;
    for (const auto& plot : data["plots"]) plot_ids.insert(plot["id"].get<std::string>());
    const std::set<std::string> expected = {"plot-build-time",     "plot-trace-rate",   "plot-compaction",
                                            "plot-update-rebuild", "plot-timing-error", "plot-stress-0",
                                            "plot-watertight",     "plot-changes"};
    EXPECT_EQ(plot_ids, expected);
    // Every plot has exactly one canvas with a data-plot marker, and no canvas lacks a plot.
    const std::regex canvas(R"re(<canvas id="([^"]+)" data-plot="[a-z-]+")re");
    std::set<std::string> canvas_ids;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), canvas); it != std::sregex_iterator();
         ++it) {
        EXPECT_TRUE(canvas_ids.insert((*it)[1]).second) << "duplicate canvas " << (*it)[1];
    }
    EXPECT_EQ(canvas_ids, expected);
    EXPECT_EQ(occurrences(html, "<canvas"), expected.size());
}

TEST_F(HtmlReport, PlotDataComesFromTheRuns) {
    const auto data = data_block(report_html(two_runs(), options_));
    std::map<std::string, nlohmann::json> plots;
    for (const auto& plot : data["plots"]) plots[plot["id"]] = plot;
    ASSERT_TRUE(plots.count("plot-stress-0"));
    const auto& stress = plots["plot-stress-0"];
    EXPECT_EQ(stress["x"]["label"], "offset");
    ASSERT_EQ(stress["datasets"].size(), 2u);  // one line per run for the one series
    const auto& points = stress["datasets"][0]["points"];
    ASSERT_EQ(points.size(), 3u);  // sorted by x, not by key text
    EXPECT_EQ(points[0]["x"], 0.001);
    EXPECT_EQ(points[1]["x"], 0.01);
    EXPECT_EQ(points[1]["y"], 2.0);
    EXPECT_EQ(points[2]["x"], 0.1);

    const auto& trace = plots["plot-trace-rate"];
    EXPECT_EQ(trace["labels"], nlohmann::json::array({"basic_triangles / b0"}));
    EXPECT_EQ(trace["datasets"][0]["values"][0], 512000.0);
    EXPECT_EQ(trace["datasets"][1]["values"][0], 4e9);

    const auto& build = plots["plot-build-time"];
    // The BLAS build time is the timing median (0.004), the TLAS its single measurement.
    ASSERT_EQ(build["datasets"][0]["points"].size(), 2u);
    EXPECT_EQ(build["datasets"][0]["points"][0]["y"], 0.004);
    EXPECT_EQ(build["datasets"][0]["points"][1]["y"], 1e-5);

    const auto& timing = plots["plot-timing-error"];
    EXPECT_EQ(timing["datasets"][0]["points"].size(), 2u);

    const auto& watertight = plots["plot-watertight"];
    EXPECT_EQ(watertight["labels"], nlohmann::json::array({"basic_triangles"}));
    EXPECT_EQ(watertight["datasets"][0]["values"][0], 4.0);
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
    EXPECT_TRUE(contains(html, "<table class=\"verdicts\">"));
    EXPECT_TRUE(data_block(html)["chartjs"].is_null());
    EXPECT_TRUE(contains(html, "window.asbenchRendered = rendered;"));
}

TEST_F(HtmlReport, VerdictTableHasAColumnPerRun) {
    const auto html = report_html(two_runs(), options_);
    const auto start = html.find("<table class=\"verdicts\">");
    const auto table = html.substr(start, html.find("</table>", start) - start);
    EXPECT_TRUE(contains(table,
                         "<th>llvmpipe (LLVM 15.0.6, 256 bits) (20240501-120000-llvmpipe)</th><th>NVIDIA "
                         "H100 (20240501-130000-nvidia)</th>"));
    // basic_triangles failed on lavapipe and passed on the GPU; gpu_only is absent from the first run.
    EXPECT_TRUE(contains(table, "<tr><td>basic_triangles</td><td>smoke</td><td class=\"verdict v-failed\""));
    EXPECT_TRUE(contains(table,
                         "<tr><td>gpu_only</td><td>full</td><td class=\"absent\">-</td><td class=\"verdict "
                         "v-passed\""));
    EXPECT_EQ(occurrences(table, "<tr><td>"), 4u);
    EXPECT_TRUE(contains(html, "class=\"banner\" data-incomplete=\"true\""));  // the first run is incomplete
}

TEST_F(HtmlReport, SizesCompactionAndCoverageTables) {
    const auto html = report_html(two_runs(), options_);
    EXPECT_TRUE(contains(html,
                         "<td>basic_triangles</td><td>mesh</td><td>build</td><td>5000000000</td><td>3 "
                         "MiB</td><td>512 KiB</td><td>2 MiB</td>"));
    EXPECT_TRUE(contains(html, "<tr><td>basic_triangles</td><td>mesh</td><td>0.667</td><td>0.667</td></tr>"));
    const auto start = html.find("<table class=\"coverage\">");
    ASSERT_NE(start, std::string::npos);
    const auto coverage = html.substr(start, html.find("</table>", start) - start);
    // closest_hit is covered by two cases, intersection and watertight by one each.
    EXPECT_TRUE(contains(coverage, "<td rowspan=\"2\">closest_hit</td>"));
    EXPECT_TRUE(contains(coverage, "<td rowspan=\"1\">intersection</td><td>aabb_spheres</td>"));
    EXPECT_TRUE(contains(coverage,
                         "<td rowspan=\"1\">watertight</td><td>basic_triangles</td><td class=\"verdict "
                         "v-failed\""));
}

TEST_F(HtmlReport, HostileTextIsEscapedEverywhere) {
    auto run = make_full_run();
    run.cases[1].name = "</script><script>alert(1)</script>";
    run.cases[1].reason = "<img src=x onerror=alert(2)>";
    const auto html = report_html({run}, options_);
    EXPECT_FALSE(contains(html, "<script>alert(1)"));
    EXPECT_FALSE(contains(html, "<img src=x"));
    EXPECT_TRUE(contains(html, "&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;"));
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
    EXPECT_TRUE(contains(html, "data-plot-empty=\"build-time\""));
    EXPECT_TRUE(contains(html, "No baseline comparison was made."));
}

}  // namespace
}  // namespace asb::report
