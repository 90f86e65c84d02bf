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
    const auto markdown = summary_markdown(make_full_run(), nullptr);
    EXPECT_TRUE(contains(markdown, "# asbench run 20240501-120000-llvmpipe\n")) << markdown;
    EXPECT_TRUE(contains(markdown, "- Cases: 3, 1 passed, 1 failed, 1 skipped\n")) << markdown;
    const auto row = row_of(markdown, "basic_triangles");
    // build rate 2.5e6 tri/s, trace 512000 rays/s, 3 MiB + 4 KiB built, ratio 2/3, worst timing error 20%
    // missed.
    EXPECT_EQ(
        row,
        "| basic_triangles | smoke | **failed** | 2.5 M | 512 k | 3 MiB | 0.667 | 20% (target missed) | 2 |")
        << markdown;
    EXPECT_EQ(row_of(markdown, "aabb_spheres"), "| aabb_spheres | smoke | passed | - | - | - | - | - | 0 |");
    EXPECT_FALSE(contains(markdown, "Change against baseline"));
    EXPECT_TRUE(contains(markdown, "No baseline comparison was made."));
}

TEST(SummaryMarkdown, ListsWhatDidNotPassWithMismatches) {
    const auto markdown = summary_markdown(make_full_run(), nullptr);
    EXPECT_TRUE(contains(markdown, "### basic_triangles: failed\n"));
    EXPECT_TRUE(contains(markdown, "- Reason: 2 rays <hit> the wrong & \"primitive\"\n"));
    EXPECT_TRUE(
        contains(markdown, "- batch b0 ray 12 closest_hit.primitive_id [R5.5 closest hit]: expected"));
    EXPECT_TRUE(contains(markdown, "- batch b0 ray 40 closest_hit.t [R5.5 closest hit] (warning): expected"));
    EXPECT_TRUE(contains(markdown, "### needs_motion_blur: skipped\n"));
    EXPECT_FALSE(contains(markdown, "### aabb_spheres"));
    EXPECT_TRUE(contains(markdown, "- Validation: VUID-vkCmdTraceRaysKHR-None-02699"));
}

TEST(SummaryMarkdown, IncompleteRunIsMarked) {
    auto run = make_full_run();
    EXPECT_TRUE(contains(summary_markdown(run, nullptr), "**INCOMPLETE RUN**"));
    run.complete = true;
    EXPECT_FALSE(contains(summary_markdown(run, nullptr), "INCOMPLETE"));
}

TEST(SummaryMarkdown, ChangesAgainstBaseline) {
    const std::vector<BaselineChangeLine> changes = {
        {"basic_triangles", "verdict", "passed -> failed", true},
        {"aabb_spheres", "timing", "trace 10% faster | noise", false},
        {"removed_case", "coverage", "case removed", true},
    };
    const auto markdown = summary_markdown(make_full_run(), &changes);
    EXPECT_TRUE(
        contains(row_of(markdown, "basic_triangles"), "| **regression** verdict: passed -> failed |"));
    EXPECT_TRUE(contains(row_of(markdown, "aabb_spheres"), "| timing: trace 10% faster \\| noise |"));
    EXPECT_TRUE(contains(row_of(markdown, "needs_motion_blur"), "| unchanged |"));
    EXPECT_TRUE(contains(markdown, "3 change(s), 2 regression(s)."));
    EXPECT_TRUE(contains(markdown, "| removed_case | coverage | case removed | **yes** |"));
    const std::vector<BaselineChangeLine> none;
    EXPECT_TRUE(contains(summary_markdown(make_full_run(), &none), "No change against the baseline."));
}

TEST(SummaryMarkdown, CellsCannotBreakTheTable) {
    auto run = make_full_run();
    run.cases[0].name = "pipe|and\nnewline";
    const auto markdown = summary_markdown(run, nullptr);
    EXPECT_FALSE(row_of(markdown, "pipe\\|and newline").empty()) << markdown;
}

}  // namespace
}  // namespace asb::report
