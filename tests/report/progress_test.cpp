#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <memory>

#include "report/progress.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using result::Verdict;
using testing::make_case;

// Captures what the reporter writes, with a clock the test moves by hand.
class Progress : public ::testing::Test {
  protected:
    void SetUp() override { file_.reset(std::tmpfile()); }

    std::string written() {
        std::fflush(file_.get());
        std::rewind(file_.get());
        std::string text;
        char buffer[4096];
        std::size_t n;
        while ((n = std::fread(buffer, 1, sizeof buffer, file_.get())) > 0) text.append(buffer, n);
        return text;
    }

    ProgressReporter reporter(bool terminal, Verbosity verbosity) {
        return ProgressReporter(file_.get(), terminal, verbosity, [this] { return now_; });
    }

    // alpha passes with metrics, beta fails with a reason and one mismatch.
    static result::CaseResult alpha() {
        auto result = make_case("alpha", "smoke", Verdict::passed);
        result.wall_seconds = 2.5;
        result.metrics = {{"blas_build_triangles_per_second:a", 2.5e6},
                          {"trace_rays_per_second:b", 1e6},
                          {"compaction_ratio:a", 0.5}};
        result::BuildRecord build;
        build.structure = "a";
        build.operation = "build";
        build.acceleration_structure_size = 2048;
        result.builds = {build};
        measure::TimingStats stats;
        stats.relative_error = 0.01;
        stats.target_reached = true;
        result.timings["trace:b"] = stats;
        return result;
    }
    static result::CaseResult beta() {
        auto result = make_case("beta", "smoke", Verdict::failed, "t off");
        compare::BatchVerdict batch;
        batch.batch = "b";
        batch.failures = 1;
        compare::Mismatch mismatch;
        mismatch.ray = 3;
        mismatch.stage = "closest_hit";
        mismatch.field = "t";
        mismatch.rule = "R5.5";
        mismatch.expected = "1";
        mismatch.observed = "2";
        mismatch.reproduce = "ray ...";
        batch.first_mismatches = {mismatch};
        result.batches = {batch};
        measure::TimingStats single;  // its one trace, not timed: no interval ("-", not "inf%")
        single.samples = {0.001};
        single.relative_error = std::numeric_limits<double>::infinity();
        result.timings["trace:b"] = single;
        return result;
    }
    static result::RunResult run_of_both() {
        result::RunResult run;
        run.cases = {alpha(), beta()};
        return run;
    }

    // Drives two cases: start at 100 s, alpha 100..110, beta 111..125.
    void drive(ProgressReporter& progress) {
        now_ = 100;
        progress.case_started("alpha", 0, 2);
        now_ = 110;
        progress.case_finished(alpha());
        now_ = 111;
        progress.case_started("beta", 1, 2);
        now_ = 125;
        progress.case_finished(beta());
        progress.finish(run_of_both(), "reports/latest");
    }

    static constexpr const char* table =
        "Case   Verdict  Build tri/s  Trace rays/s  B/prim  AS size  Compaction  Timing err  Mismatches  Warnings\n"
        "alpha  passed   2.5 M        1 M           -       2 KiB    0.500       1%          0           -\n"
        "beta   failed   -            -             -       -        -           -           1           -\n";

    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, std::fclose};
    double now_ = 100;
};

TEST_F(Progress, TerminalShowsOneUpdatingLine) {
    now_ = 100;
    auto progress = reporter(true, Verbosity::normal);
    drive(progress);
    const std::string expected =
        std::string("\r\033[K[0/2] 0:00 elapsed, time left unknown | alpha") +
        "\r\033[K[1/2] 0:10 elapsed, ~0:10 left" + "\r\033[K[1/2] 0:11 elapsed, ~0:10 left | beta" +
        "\r\033[K[2/2] failed beta (1.00 s): t off\n" + "\r\033[K[2/2] 0:25 elapsed, ~0:00 left" +
        "\r\033[K" + table + "2 case(s): 1 failed, 1 passed in 0:25\nReport: reports/latest\n";
    EXPECT_EQ(written(), expected);
}

TEST_F(Progress, EstimateUsesMeanTimePerFinishedCase) {
    now_ = 0;
    auto progress = reporter(true, Verbosity::normal);
    progress.case_started("a", 0, 5);
    now_ = 30;
    progress.case_finished(make_case("a", "smoke", Verdict::passed));
    now_ = 40;
    progress.case_started("b", 1, 5);
    now_ = 90;
    progress.case_finished(make_case("b", "smoke", Verdict::skipped, "no"));
    // two cases in 90 s: 45 s each, three left.
    const std::string text = written();
    EXPECT_NE(text.find("\r\033[K[2/5] 1:30 elapsed, ~2:15 left"), std::string::npos) << text;
    EXPECT_NE(text.find("\r\033[K[1/5] 0:40 elapsed, ~2:00 left | b"), std::string::npos) << text;
}

TEST_F(Progress, PlainLinesWhenNotATerminal) {
    now_ = 100;
    auto progress = reporter(false, Verbosity::normal);
    drive(progress);
    const std::string expected = std::string("[1/2] passed alpha (2.50 s)\n") +
                                 "[2/2] failed beta (1.00 s): t off\n" + table +
                                 "2 case(s): 1 failed, 1 passed in 0:25\nReport: reports/latest\n";
    EXPECT_EQ(written(), expected);
}

TEST_F(Progress, VerboseAddsStartsAndMismatches) {
    now_ = 100;
    auto progress = reporter(false, Verbosity::verbose);
    drive(progress);
    const std::string expected = std::string("[1/2] start alpha\n") + "[1/2] passed alpha (2.50 s)\n" +
                                 "[2/2] start beta\n" + "[2/2] failed beta (1.00 s): t off\n" +
                                 "    batch b ray 3 closest_hit.t [R5.5]: expected 1, observed 2\n" + table +
                                 "2 case(s): 1 failed, 1 passed in 0:25\nReport: reports/latest\n";
    EXPECT_EQ(written(), expected);
}

TEST_F(Progress, QuietShowsOnlyProblemsAndCounts) {
    now_ = 100;
    auto progress = reporter(true, Verbosity::quiet);
    drive(progress);
    EXPECT_EQ(written(),
              "[2/2] failed beta (1.00 s): t off\n2 case(s): 1 failed, 1 passed in 0:25\n"
              "Report: reports/latest\n");
}

TEST_F(Progress, WarnedAndRegressedCasesShowWhyEvenWhenQuiet) {
    now_ = 100;
    auto progress = reporter(true, Verbosity::quiet);
    auto fan = make_case("fan", "stress", Verdict::warned);
    compare::BatchVerdict batch;
    batch.warnings = 1126;
    batch.warnings_by_rule["R2.1 watertightness"] = 1126;
    fan.batches.push_back(batch);
    auto slower = make_case("grid", "perf", Verdict::regressed);
    result::MetricChange change;
    change.metric = "trace:ortho_1m";
    change.relative_change = 0.35;
    change.threshold = 0.05;
    change.against = "baseline b (3 runs)";
    change.model = "run-to-run noise";
    slower.changes.push_back(change);
    progress.case_started("fan", 0, 2);
    progress.case_finished(fan);
    progress.case_started("grid", 1, 2);
    progress.case_finished(slower);
    result::RunResult run;
    run.cases = {fan, slower};
    progress.finish(run, "");
    const std::string text = written();
    EXPECT_NE(text.find("[1/2] warned fan (1.00 s) (1126 warnings: R2.1 watertightness)\n"), std::string::npos)
        << text;
    EXPECT_NE(text.find("[2/2] regressed grid (1.00 s) (trace:ortho_1m +35.0%)\n"), std::string::npos) << text;
    EXPECT_NE(text.find("2 case(s): 1 regressed, 1 warned in"), std::string::npos) << text;
    EXPECT_NE(text.find("REGRESSION grid: trace:ortho_1m +35.0% (99% interval"), std::string::npos) << text;
}

TEST_F(Progress, IncompleteRunIsSaid) {
    now_ = 0;
    auto progress = reporter(false, Verbosity::quiet);
    result::RunResult run;
    run.complete = false;
    run.cases = {alpha()};
    now_ = 3725;
    progress.finish(run, {});
    EXPECT_EQ(written(), "1 case(s): 1 passed in 1:02:05\nINCOMPLETE run: interrupted after 1 case(s)\n");
}

TEST(FormatClock, MinutesAndHours) {
    EXPECT_EQ(format_clock(0), "0:00");
    EXPECT_EQ(format_clock(59.4), "0:59");
    EXPECT_EQ(format_clock(61), "1:01");
    EXPECT_EQ(format_clock(3600), "1:00:00");
    EXPECT_EQ(format_clock(-5), "0:00");
}

}  // namespace
}  // namespace asb::report
