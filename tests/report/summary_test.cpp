#include <gtest/gtest.h>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using testing::make_full_run;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// The table row of a case (the line starting "| <name> |").
std::string row_of(const std::string& markdown, const std::string& name) {
    const auto start = markdown.find("\n| " + name + " |");
    if (start == std::string::npos) return "";
    return markdown.substr(start + 1, markdown.find('\n', start + 1) - start - 1);
}

TEST(SummaryMarkdown, TableHoldsVerdictsAndKeyMetrics) {
    const auto markdown = summary_markdown(make_full_run());
    EXPECT_TRUE(contains(markdown, "# asbench run 20240501-120000-llvmpipe\n")) << markdown;
    EXPECT_TRUE(contains(markdown, "- Cases: 3: 1 failed, 1 skipped, 1 passed\n")) << markdown;
    const auto row = row_of(markdown, "basic_triangles");
    // build rate 2.5e6 tri/s, trace 512000 rays/s, 3 MiB + 4 KiB built, ratio 2/3, worst timing error 20%
    // missed.
    EXPECT_EQ(row,
              "| basic_triangles | smoke | **failed** | 1 warning: R5.5 closest hit | 2.5 M | 512 k | 62.9 | 3 MiB | "
              "0.667 | 20% (target missed) | 2 |")
        << markdown;
    EXPECT_EQ(row_of(markdown, "aabb_spheres"), "| aabb_spheres | smoke | passed | - | - | - | - | - | - | - | 0 |");
    EXPECT_FALSE(contains(markdown, "Change against baseline"));
    EXPECT_TRUE(contains(markdown, "No baseline comparison was made."));
}

TEST(SummaryMarkdown, WhatNeedsAttentionComesFirst) {
    auto run = make_full_run();
    auto slower = testing::make_case("slower_trace", "perf", result::Verdict::regressed, "");
    result::MetricChange change;
    change.metric = "trace:ortho_1m";
    change.against = "baseline lavapipe-25.0.7 (3 runs)";
    change.model = "run-to-run noise";
    change.relative_change = 0.352;
    change.ci_low = 0.2;
    change.ci_high = 0.51;
    change.p_value = 0.0012;
    change.threshold = 0.05;
    slower.changes.push_back(change);
    run.cases.push_back(slower);
    const auto markdown = summary_markdown(run);
    const auto attention = markdown.find("## Needs attention");
    ASSERT_NE(attention, std::string::npos) << markdown;
    EXPECT_LT(attention, markdown.find("## Cases\n"));
    EXPECT_TRUE(contains(markdown, "- **basic_triangles**: failed - 2 rays <hit> the wrong & \"primitive\"\n"));
    EXPECT_TRUE(contains(markdown, "  - batch b0 ray 12 closest_hit.primitive_id [R5.5 closest hit]: expected"));
    EXPECT_TRUE(contains(markdown, "  - validation: VUID-vkCmdTraceRaysKHR-None-02699"));
    EXPECT_TRUE(contains(markdown, "- **slower_trace**: regressed\n  - regression: trace:ortho_1m +35.2% (99% interval "
                                   "+20.0% to +51.0%, p = 0.0012, threshold 5%, run-to-run noise) against baseline "
                                   "lavapipe-25.0.7 (3 runs)\n"))
        << markdown;
    EXPECT_TRUE(contains(markdown, "### Warned (SHOULD rules; failures under --strict)\n\n- basic_triangles: 1 "
                                   "warning: R5.5 closest hit\n"))
        << markdown;
    EXPECT_FALSE(contains(markdown, "**aabb_spheres**"));
    EXPECT_FALSE(contains(markdown, "**needs_motion_blur**"));  // skipped is not a problem
}

TEST(SummaryMarkdown, IncompleteRunIsMarked) {
    auto run = make_full_run();
    EXPECT_TRUE(contains(summary_markdown(run), "**INCOMPLETE RUN**"));
    run.complete = true;
    EXPECT_FALSE(contains(summary_markdown(run), "INCOMPLETE"));
}

TEST(SummaryMarkdown, ChangesAgainstBaseline) {
    auto run = make_full_run();
    result::BaselineComparison baseline;
    baseline.baseline_key = "llvmpipe-25.0.1";
    baseline.path = "baselines/llvmpipe-25.0.1.json";
    baseline.runs = 3;
    baseline.changes = {
        {"basic_triangles", "verdict", "passed -> failed", true, true},
        {"aabb_spheres", "timing", "trace 10% faster | noise", false, true},
        {"removed_case", "coverage", "case removed", true, true},
        {"unselected", "case_missing", "passed -> (none)", false, false},
        {"other_unselected", "case_missing", "passed -> (none)", false, false},
    };
    run.baseline = baseline;
    const auto markdown = summary_markdown(run);
    EXPECT_TRUE(contains(row_of(markdown, "basic_triangles"), "| **regression** verdict: passed -> failed |"));
    EXPECT_TRUE(contains(row_of(markdown, "aabb_spheres"), "| timing: trace 10% faster \\| noise |"));
    EXPECT_TRUE(contains(row_of(markdown, "needs_motion_blur"), "| unchanged |"));
    EXPECT_TRUE(contains(markdown, "Baseline `llvmpipe-25.0.1` (3 run(s)), baselines/llvmpipe-25.0.1.json."));
    EXPECT_TRUE(contains(markdown, "3 change(s), 2 regression(s)."));
    EXPECT_TRUE(contains(markdown, "| removed_case | coverage | case removed | **yes** |"));
    // Uninformative changes are counted in one line, not listed.
    EXPECT_FALSE(contains(markdown, "| unselected |"));
    EXPECT_TRUE(contains(markdown, "2 uninformative (cases this run did not select"));
    run.baseline->changes.clear();
    EXPECT_TRUE(contains(summary_markdown(run), "No change against the baseline."));
}

TEST(SummaryMarkdown, AbRunShowsEveryRatio) {
    auto run = make_full_run();
    result::AbComparison ab;
    ab.a_label = "default device";
    ab.b_label = "LP_NUM_THREADS=1";
    ab.a_device = run.device;
    ab.metrics.push_back({"grid", "trace:rays", "slower", 1.94, 1.9, 1.99, 0.992, 12, 0.1, 0.194});
    ab.metrics.push_back({"grid", "blas_build:grid", "unresolved", 1.001, 0.98, 1.02, 0.992, 30, 0.01, 0.01001});
    run.ab = ab;
    const auto markdown = summary_markdown(run);
    EXPECT_TRUE(contains(markdown, "## A/B: B over A\n\n- A: default device (llvmpipe")) << markdown;
    EXPECT_TRUE(contains(markdown, "| grid | trace:rays | 0.1 s | 0.194 s | 1.9400 | 1.9000 .. 1.9900 | 12 | **slower** |"))
        << markdown;
    EXPECT_TRUE(contains(markdown, "| grid | blas_build:grid | 0.01 s | 0.01 s | 1.0010 | 0.9800 .. 1.0200 | 30 | unresolved |"))
        << markdown;
}

TEST(SummaryMarkdown, CellsCannotBreakTheTable) {
    auto run = make_full_run();
    run.cases[0].name = "pipe|and\nnewline";
    const auto markdown = summary_markdown(run);
    EXPECT_FALSE(row_of(markdown, "pipe\\|and newline").empty()) << markdown;
}

}  // namespace
}  // namespace asb::report
