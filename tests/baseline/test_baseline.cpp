#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "baseline/baseline.hpp"
#include "measure/repeat.hpp"
#include "measure/statistics.hpp"

namespace asb::baseline {
namespace {

namespace fs = std::filesystem;
using result::Verdict;

std::vector<double> lognormal_samples(uint64_t seed, size_t count, double median, double sigma) {
    std::mt19937_64 generator(seed);
    std::lognormal_distribution<double> distribution(std::log(median), sigma);
    std::vector<double> samples(count);
    for (double& sample : samples) sample = distribution(generator);
    return samples;
}

// A repeated timing, as the runner records one (a single measurement is not a baseline figure).
measure::TimingStats steady(std::vector<double> samples) {
    measure::TimingStats stats = measure::summarize(std::move(samples));
    stats.method.kind = "steady";
    return stats;
}

result::CaseResult passing_case() {
    result::CaseResult result;
    result.name = "tri/basic";
    result.file = "cases/tri/basic.json";
    result.verdict = Verdict::passed;
    result::BuildRecord build;
    build.structure = "blas0";
    build.operation = "build";
    build.build_flags = 0x2;
    build.geometry_count = 1;
    build.primitive_count = 1024;
    build.acceleration_structure_size = 65536;
    build.build_scratch_size = 32768;
    build.update_scratch_size = 0;
    build.compacted_size = 40960;
    result.builds.push_back(build);
    result::BuildRecord tlas = build;
    tlas.structure = "tlas";
    tlas.compacted_size.reset();
    tlas.acceleration_structure_size = 4096;
    result.builds.push_back(tlas);
    result.builds.push_back(tlas);  // the same structure built twice
    result.builds.back().acceleration_structure_size = 4352;
    result.metrics["compaction_ratio:blas0"] = 0.625;
    result.metrics["bytes_per_triangle:blas0"] = 64.0;
    result.metrics["bytes_per_triangle:empty"] = std::numeric_limits<double>::quiet_NaN();
    result.metrics["blas_build_triangles_per_second:blas0"] = 1.25e9;
    result.facts["compaction"] = "compacted size smaller than original size";
    result.timings["blas_build:blas0"] = steady(lognormal_samples(1, 30, 1e-3, 0.05));
    result.timings["tlas_build"] = steady({2e-4, 2.1e-4, 1.9e-4});  // too few for a 95% interval
    result.timings["trace:once"] = measure::single_measurement(3e-4, 4e-4);  // not a baseline figure
    return result;
}

result::RunResult sample_run() {
    result::RunResult run;
    run.run_id = "20240611-101500-test-gpu";
    run.started_utc = "2024-06-11T10:15:00Z";
    run.asbench_version = "0.1.0";
    run.device.name = "Test GPU";
    run.device.driver_name = "testdriver";
    run.device.driver_info = "1.2.3 (build 7)";
    run.device.driver_version = "1.2.3";
    run.device.vendor_id = 0x10de;
    run.device.device_id = 0x2684;
    run.device.api_version = "1.3.277";
    run.device.driver_uuid = "00112233445566778899aabbccddeeff";
    run.device.baseline_key = "test-gpu-1.2.3";
    run.cases.push_back(passing_case());
    result::CaseResult skipped;
    skipped.name = "tri/skipped";
    skipped.verdict = Verdict::skipped;
    skipped.reason = "rayQuery not supported";
    run.cases.push_back(skipped);
    result::CaseResult known_bug;
    known_bug.name = "rt/known-bug";
    known_bug.verdict = Verdict::expected_failure;  // mapped by the runner
    known_bug.reason = "driver bug 42: closest hit misses on shared edges";
    run.cases.push_back(known_bug);
    return run;
}

result::CaseResult& case_named(result::RunResult& run, const std::string& name) {
    return *std::find_if(run.cases.begin(), run.cases.end(), [&](const auto& c) { return c.name == name; });
}

std::string file_text(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file << text;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

class BaselineFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        folder_ =
            fs::temp_directory_path() / ("asb-test-baseline-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(folder_);
        fs::create_directories(folder_);
    }
    void TearDown() override { fs::remove_all(folder_); }

    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& entry : fs::directory_iterator(folder_))
            names.push_back(entry.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    std::string error_reading(const fs::path& path) const {
        try {
            read_baseline(path);
        } catch (const BaselineError& error) {
            return error.what();
        }
        ADD_FAILURE() << "reading " << path << " did not fail";
        return "";
    }

    fs::path folder_;
};

// ---- model ----

TEST(VerdictNames, RoundTripEveryVerdict) {
    EXPECT_EQ(result::verdicts_worst_first().size(), 11u);  // oracle_disagreement the eleventh
    for (Verdict verdict : result::verdicts_worst_first()) {
        std::optional<Verdict> back = result::verdict_from_string(result::to_string(verdict));
        ASSERT_TRUE(back.has_value()) << result::to_string(verdict);
        EXPECT_EQ(*back, verdict);
    }
    EXPECT_EQ(result::to_string(Verdict::timed_out), "timed_out");
    EXPECT_FALSE(result::verdict_from_string("pased").has_value());
}

TEST(ExactMetrics, SizesAndSizeDerivedMetricsButNoTimingDerivedOnes) {
    std::map<std::string, ExactValue> metrics = exact_metrics_of(passing_case());
    ASSERT_TRUE(metrics.count("build:blas0:acceleration_structure_size"));
    EXPECT_EQ(std::get<uint64_t>(metrics["build:blas0:acceleration_structure_size"]), 65536u);
    EXPECT_EQ(std::get<uint64_t>(metrics["build:blas0:compacted_size"]), 40960u);
    EXPECT_EQ(std::get<uint64_t>(metrics["build:tlas:acceleration_structure_size"]), 4096u);
    EXPECT_EQ(std::get<uint64_t>(metrics["build:tlas#2:acceleration_structure_size"]), 4352u);
    EXPECT_FALSE(metrics.count("build:tlas:compacted_size"));
    EXPECT_DOUBLE_EQ(std::get<double>(metrics["compaction_ratio:blas0"]), 0.625);
    EXPECT_FALSE(metrics.count("blas_build_triangles_per_second:blas0"));
    EXPECT_TRUE(is_timing_derived_metric("trace_rays_per_second:primary"));
    EXPECT_TRUE(is_timing_derived_metric("update_over_rebuild:blas0"));
    // Found by a baseline of two H200 perf runs, which refused to agree on this "size".
    EXPECT_TRUE(is_timing_derived_metric("trace_after_updates_over_rebuilt:ortho_250k@surface"));
    EXPECT_FALSE(is_timing_derived_metric("compaction_ratio:blas0"));
    EXPECT_FALSE(is_timing_derived_metric("bytes_per_triangle:blas0"));
    EXPECT_TRUE(exactly_equal(uint64_t{3}, 3.0));
    EXPECT_FALSE(exactly_equal(uint64_t{3}, 3.0000000000000004));
    EXPECT_TRUE(
        exactly_equal(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()));
}

TEST(TimingRun, KeepsTheRunsMedianAndInterval) {
    measure::TimingStats stats = steady(lognormal_samples(3, 1000, 1e-3, 0.2));
    TimingRun run = timing_run_of("r1", stats);
    EXPECT_EQ(run.run_id, "r1");
    EXPECT_EQ(run.sample_count, 1000u);
    EXPECT_EQ(run.median, stats.median);
    EXPECT_EQ(run.ci_low, stats.ci_low);
    EXPECT_EQ(run.ci_high, stats.ci_high);
    const measure::RunFigure figure = figure_of(run);
    EXPECT_EQ(figure.median, stats.median);
    EXPECT_EQ(figure.samples, 1000u);
}

TEST(BaselinePath, KeyNamesTheFile) {
    result::DeviceIdentity device;
    device.baseline_key = "nvidia-rtx-4090-550.54.14";
    EXPECT_EQ(baseline_path("baselines", device), fs::path("baselines/nvidia-rtx-4090-550.54.14.json"));
    device.baseline_key = "../etc/passwd";
    EXPECT_THROW(baseline_path("baselines", device), BaselineError);
    device.baseline_key = "";
    EXPECT_THROW(baseline_path("baselines", device), BaselineError);
}

// ---- making and updating ----

TEST(FromRun, KeepsVerdictsMetricsTimingsAndExpectedFailures) {
    Baseline baseline = from_run(sample_run(), false);
    EXPECT_EQ(baseline.baseline_key, "test-gpu-1.2.3");
    ASSERT_EQ(baseline.cases.size(), 3u);
    EXPECT_EQ(baseline.cases.at("tri/skipped").verdict, Verdict::skipped);
    EXPECT_EQ(baseline.cases.at("rt/known-bug").verdict, Verdict::expected_failure);
    EXPECT_EQ(baseline.expected_failures.at("rt/known-bug"),
              "driver bug 42: closest hit misses on shared edges");
    const BaselineCase& basic = baseline.cases.at("tri/basic");
    ASSERT_EQ(basic.timings.at("blas_build:blas0").size(), 1u);
    EXPECT_EQ(basic.timings.at("blas_build:blas0").front().run_id, "20240611-101500-test-gpu");
    EXPECT_EQ(basic.timings.at("blas_build:blas0").front().sample_count, 30u);
    EXPECT_FALSE(basic.timings.count("trace:once"));  // one measurement: no figure of the run
    EXPECT_EQ(basic.facts.at("compaction"), "compacted size smaller than original size");
    ASSERT_EQ(baseline.runs.size(), 1u);
    EXPECT_TRUE(baseline.runs.front().complete);
}

result::RunResult rerun_of(const result::RunResult& run, const std::string& id, uint64_t seed, double factor = 1) {
    result::RunResult again = run;
    again.run_id = id;
    std::vector<double> samples = lognormal_samples(seed, 30, 1e-3 * factor, 0.05);
    case_named(again, "tri/basic").timings["blas_build:blas0"] = steady(samples);
    return again;
}

TEST(FromRuns, EveryRunGivesEachTimingAFigure) {
    const result::RunResult first = sample_run();
    const std::vector<result::RunResult> runs{first, rerun_of(first, "r2", 11, 1.1), rerun_of(first, "r3", 12, 0.9)};
    Baseline baseline = from_runs(runs, false);
    ASSERT_EQ(baseline.runs.size(), 3u);
    EXPECT_EQ(baseline.runs.back().run_id, "r3");
    const auto& figures = baseline.cases.at("tri/basic").timings.at("blas_build:blas0");
    ASSERT_EQ(figures.size(), 3u);
    EXPECT_EQ(figures[1].run_id, "r2");
    EXPECT_NEAR(figures[1].median, 1.1e-3, 0.05e-3);
    EXPECT_NEAR(figures[2].median, 0.9e-3, 0.05e-3);
}

TEST(FromRuns, RefusesIncompleteRunsOtherDevicesAndSizesThatDisagree) {
    result::RunResult interrupted = sample_run();
    interrupted.complete = false;
    try {
        from_run(interrupted, false);
        ADD_FAILURE() << "an interrupted run became a baseline";
    } catch (const BaselineError& error) {
        EXPECT_NE(std::string(error.what()).find("incomplete"), std::string::npos) << error.what();
    }
    result::RunResult other = rerun_of(sample_run(), "r2", 5);
    other.device.baseline_key = "other-gpu-2.0";
    EXPECT_THROW(from_runs({sample_run(), other}, false), BaselineError);
    result::RunResult bigger = rerun_of(sample_run(), "r2", 5);
    case_named(bigger, "tri/basic").builds[0].acceleration_structure_size += 256;
    try {
        from_runs({sample_run(), bigger}, false);
        ADD_FAILURE() << "runs that disagree on a size became one baseline";
    } catch (const BaselineError& error) {
        EXPECT_NE(std::string(error.what()).find("build:blas0:acceleration_structure_size"), std::string::npos)
            << error.what();
    }
}

TEST(UpdateBaseline, AppendAddsRunsOnceAndKeepsTheNewest) {
    Baseline baseline = from_run(sample_run(), false);
    UpdateOptions append;
    append.append = true;
    baseline = update_baseline(baseline, {rerun_of(sample_run(), "r2", 2)}, append);
    baseline = update_baseline(baseline, {rerun_of(sample_run(), "r2", 2)}, append);  // the same run again
    ASSERT_EQ(baseline.runs.size(), 2u);
    EXPECT_EQ(baseline.cases.at("tri/basic").timings.at("blas_build:blas0").size(), 2u);
    for (size_t i = 3; i < max_timing_runs + 5; ++i) {
        const std::string id = std::string("r").append(std::to_string(i));
        baseline = update_baseline(baseline, {rerun_of(sample_run(), id, i)}, append);
    }
    const auto& figures = baseline.cases.at("tri/basic").timings.at("blas_build:blas0");
    ASSERT_EQ(figures.size(), max_timing_runs);
    EXPECT_EQ(figures.back().run_id, "r" + std::to_string(max_timing_runs + 4));
    // Without append, the runs given replace the figures.
    Baseline replaced = update_baseline(baseline, {rerun_of(sample_run(), "fresh", 3)}, {});
    EXPECT_EQ(replaced.cases.at("tri/basic").timings.at("blas_build:blas0").size(), 1u);
}

TEST(FromRun, RefusesUnexpectedFailuresUnlessTold) {
    result::RunResult run = sample_run();
    case_named(run, "tri/skipped").verdict = Verdict::crashed;
    result::CaseResult failing = passing_case();
    failing.name = "tri/broken";
    failing.verdict = Verdict::failed;
    failing.reason = "R2.1 watertightness: 12 rays";
    run.cases.push_back(failing);
    try {
        from_run(run, false);
        ADD_FAILURE() << "a run with failures became a baseline";
    } catch (const BaselineError& error) {
        std::string message = error.what();
        EXPECT_NE(message.find("tri/broken: failed (R2.1 watertightness: 12 rays)"), std::string::npos)
            << message;
        EXPECT_NE(message.find("tri/skipped: crashed"), std::string::npos) << message;
        EXPECT_EQ(message.find("rt/known-bug"), std::string::npos) << message;  // expected: not listed
    }
    Baseline allowed = from_run(run, true);
    EXPECT_EQ(allowed.cases.at("tri/broken").verdict, Verdict::failed);

    result::RunResult duplicate = sample_run();
    duplicate.cases.push_back(passing_case());
    EXPECT_THROW(from_run(duplicate, true), BaselineError);
}

TEST(UpdateBaseline, PreservesExpectedFailuresAndReasons) {
    Baseline existing = from_run(sample_run(), false);
    existing.expected_failures["rt/known-bug"] = "hand-written: driver bug 42, fixed in 1.3";
    existing.expected_failures["rt/not-run-here"] = "hand-written: only on big scenes";

    result::RunResult rerun = sample_run();
    rerun.cases.erase(rerun.cases.begin() + 1);                   // tri/skipped not in this (filtered) run
    case_named(rerun, "rt/known-bug").verdict = Verdict::failed;  // raw verdict, not mapped
    Baseline updated = update_baseline(existing, {rerun}, {});
    EXPECT_EQ(updated.expected_failures, existing.expected_failures);
    EXPECT_EQ(updated.cases.at("rt/known-bug").verdict, Verdict::expected_failure);
    EXPECT_TRUE(updated.cases.count("tri/skipped"));  // kept from the existing baseline
    UpdateOptions only_this_run;
    only_this_run.keep_cases_not_in_run = false;
    EXPECT_FALSE(update_baseline(existing, {rerun}, only_this_run).cases.count("tri/skipped"));

    case_named(rerun, "rt/known-bug").verdict = Verdict::passed;
    Baseline fixed = update_baseline(existing, {rerun}, {});
    EXPECT_EQ(fixed.cases.at("rt/known-bug").verdict, Verdict::unexpected_pass);
    EXPECT_EQ(fixed.expected_failures.at("rt/known-bug"), "hand-written: driver bug 42, fixed in 1.3");

    // Without the existing list the same raw failure is unexpected.
    case_named(rerun, "rt/known-bug").verdict = Verdict::failed;
    EXPECT_THROW(from_run(rerun, false), BaselineError);

    result::RunResult other_device = sample_run();
    other_device.device.baseline_key = "other-gpu-2.0";
    EXPECT_THROW(update_baseline(existing, {other_device}, {}), BaselineError);
}

// ---- expected failures ----

TEST(ExpectedFailures, MapVerdicts) {
    EXPECT_EQ(apply_expectation(Verdict::failed, true), Verdict::expected_failure);
    EXPECT_EQ(apply_expectation(Verdict::passed, true), Verdict::unexpected_pass);
    EXPECT_EQ(apply_expectation(Verdict::warned, true), Verdict::unexpected_pass);  // passed, with warnings
    EXPECT_EQ(apply_expectation(Verdict::crashed, true), Verdict::crashed);
    EXPECT_EQ(apply_expectation(Verdict::skipped, true), Verdict::skipped);
    EXPECT_EQ(apply_expectation(Verdict::failed, false), Verdict::failed);
    EXPECT_EQ(apply_expectation(Verdict::passed, false), Verdict::passed);

    Baseline baseline = from_run(sample_run(), false);
    baseline.expected_failures["tri/basic"] = "bug 7";
    result::RunResult run = sample_run();
    EXPECT_EQ(expected_verdict(baseline, case_named(run, "tri/basic")), Verdict::unexpected_pass);
    case_named(run, "tri/basic").verdict = Verdict::failed;
    case_named(run, "tri/basic").reason = "R5.5 closest hit: 3 rays";
    apply_expected_failures(baseline, run);
    EXPECT_EQ(case_named(run, "tri/basic").verdict, Verdict::expected_failure);
    EXPECT_EQ(case_named(run, "tri/basic").reason,
              "expected failure: bug 7 (observed: R5.5 closest hit: 3 rays)");
    EXPECT_EQ(case_named(run, "tri/skipped").verdict, Verdict::skipped);
}

// ---- files ----

TEST_F(BaselineFiles, RoundTripWriteReadEqual) {
    Baseline baseline = from_run(sample_run(), false);
    baseline.cases.at("tri/basic").exact_metrics["integral_ratio:blas0"] =
        2.0;  // a double that looks integral
    fs::path path = baseline_path(folder_ / "baselines", sample_run().device);
    write_baseline(baseline, path);
    Baseline back = read_baseline(path);
    EXPECT_TRUE(back == baseline);
    EXPECT_EQ(to_json_text(back), file_text(path));
    const BaselineCase& basic = back.cases.at("tri/basic");
    EXPECT_TRUE(std::holds_alternative<double>(basic.exact_metrics.at("integral_ratio:blas0")));
    EXPECT_TRUE(std::holds_alternative<uint64_t>(basic.exact_metrics.at("build:blas0:primitive_count")));
    EXPECT_TRUE(std::isnan(std::get<double>(basic.exact_metrics.at("bytes_per_triangle:empty"))));
    EXPECT_EQ(basic.timings.at("blas_build:blas0").front().median,
              passing_case().timings.at("blas_build:blas0").median);  // bit for bit
    EXPECT_EQ(file_text(path).rfind("{\n  \"schema_version\": 2,", 0), 0u);
}

// A schema 1 file (one run's summary and samples) reads as a baseline of that one run.
TEST_F(BaselineFiles, SchemaOneFilesStillRead) {
    const std::string old_text = R"({
  "schema_version": 1, "format": "asbench-baseline", "baseline_key": "test-gpu-1.2.3",
  "device": {"name": "Test GPU", "driver_name": "testdriver", "driver_info": "", "driver_version": "1.2.3",
             "vendor_id": 4318, "device_id": 9860, "api_version": "1.3.277", "driver_uuid": "00"},
  "source_run": {"run_id": "old-run", "started_utc": "2024-06-11T10:15:00Z", "asbench_version": "0.1.0"},
  "expected_failures": {},
  "cases": {"tri/basic": {"verdict": "passed", "reason": "", "exact_metrics": {}, "facts": {},
    "timings": {"blas_build:blas0": {"sample_count": 12, "median": 0.001, "mad": 1e-05, "ci_low": 0.00098,
      "ci_high": 0.00102, "ci_coverage": 0.96, "relative_error": 0.02, "samples": [0.001, 0.00099]}}}}
})";
    const fs::path path = folder_ / "old.json";
    write_text(path, old_text);
    const Baseline baseline = read_baseline(path);
    EXPECT_EQ(baseline.schema_version, baseline_schema_version);
    ASSERT_EQ(baseline.runs.size(), 1u);
    EXPECT_EQ(baseline.runs.front().run_id, "old-run");
    const auto& figures = baseline.cases.at("tri/basic").timings.at("blas_build:blas0");
    ASSERT_EQ(figures.size(), 1u);
    EXPECT_EQ(figures.front().run_id, "old-run");
    EXPECT_EQ(figures.front().median, 0.001);
    EXPECT_EQ(figures.front().ci_high, 0.00102);
    EXPECT_EQ(figures.front().sample_count, 12u);
}

// RLIMIT_FSIZE makes write() fail part way (EFBIG) even for root: the old file must survive whole.
TEST_F(BaselineFiles, FailingWriteLeavesTheOldFileIntact) {
    fs::path path = folder_ / "test-gpu-1.2.3.json";
    Baseline old_baseline = from_run(sample_run(), false);
    write_baseline(old_baseline, path);
    const std::string old_text = file_text(path);

    result::RunResult bigger = sample_run();
    for (int i = 0; i < 40; ++i)
        bigger.cases.front().timings["trace:batch" + std::to_string(i)] = steady(lognormal_samples(9, 20, 1e-3, 0.1));
    Baseline new_baseline = from_run(bigger, false);
    ASSERT_GT(to_json_text(new_baseline).size(), 4096u);

    rlimit saved{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = saved;
    small.rlim_cur = 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    bool threw = false;
    std::string message;
    try {
        write_baseline(new_baseline, path);
    } catch (const BaselineError& error) {
        threw = true;
        message = error.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previous_handler);

    EXPECT_TRUE(threw);
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_EQ(file_text(path), old_text);
    EXPECT_TRUE(read_baseline(path) == old_baseline);
    EXPECT_EQ(entries(), std::vector<std::string>{"test-gpu-1.2.3.json"});  // no temporary left behind
}

TEST_F(BaselineFiles, WritingOntoADirectoryFailsAndLeavesItAlone) {
    fs::path path = folder_ / "test-gpu-1.2.3.json";
    fs::create_directories(path);
    write_text(path / "keep.txt", "precious");
    EXPECT_THROW(write_baseline(from_run(sample_run(), false), path), BaselineError);
    EXPECT_TRUE(fs::is_directory(path));
    EXPECT_EQ(file_text(path / "keep.txt"), "precious");
    EXPECT_EQ(entries(), std::vector<std::string>{"test-gpu-1.2.3.json"});
    EXPECT_NE(error_reading(path).find("is a folder"), std::string::npos);
}

TEST_F(BaselineFiles, MalformedFilesGiveClearErrors) {
    const fs::path path = folder_ / "bad.json";
    const std::string good = to_json_text(from_run(sample_run(), false));
    auto error_for = [&](const std::string& text) {
        write_text(path, text);
        std::string message = error_reading(path);
        EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << "names the file: " << message;
        return message;
    };
    EXPECT_NE(error_for(good.substr(0, good.size() / 2)).find("not valid JSON"), std::string::npos);
    EXPECT_NE(error_for("[1, 2]").find("expected a baseline object"), std::string::npos);
    EXPECT_NE(
        error_for(replaced(good, "\"schema_version\"", "\"version\"")).find("missing \"schema_version\""),
        std::string::npos);
    EXPECT_NE(error_for(replaced(good, "\"schema_version\": 2", "\"schema_version\": 7")).find("newer"),
              std::string::npos);
    EXPECT_NE(error_for(replaced(good, "\"complete\": true", "\"complete\": false")).find("incomplete run"),
              std::string::npos);
    EXPECT_NE(error_for(replaced(good, "\"asbench-baseline\"", "\"asbench-results\"")).find("format"),
              std::string::npos);
    std::string verdict_error =
        error_for(replaced(good, "\"verdict\": \"passed\"", "\"verdict\": \"pased\""));
    EXPECT_NE(verdict_error.find("cases.\"tri/basic\".verdict: unknown verdict \"pased\""), std::string::npos)
        << verdict_error;
    std::string missing = error_for(replaced(good, "\"reason\": \"\",", ""));
    EXPECT_NE(missing.find("cases.\"tri/basic\": missing \"reason\""), std::string::npos) << missing;
    std::string median_error = error_for(replaced(good, "\"median\": ", "\"median\": \"fast\", \"x\": "));
    EXPECT_NE(median_error.find("cases.\"tri/basic\".timings.\"blas_build:blas0\".runs[0].median: expected a number"),
              std::string::npos)
        << median_error;
    std::string size_error = error_for(replaced(good, "\"build:blas0:acceleration_structure_size\": 65536",
                                                "\"build:blas0:acceleration_structure_size\": -65536"));
    EXPECT_NE(size_error.find("negative"), std::string::npos) << size_error;
    EXPECT_NE(error_reading(folder_ / "absent.json").find("no such file"), std::string::npos);
}

// ---- comparing ----

TEST(CompareWithBaseline, UnchangedRunHasNoChanges) {
    Baseline baseline = from_run(sample_run(), false);
    Comparison comparison = compare_with_baseline(baseline, sample_run());
    for (const Change& change : comparison.changes) ADD_FAILURE() << describe(change);
    EXPECT_FALSE(comparison.regressed);
}

TEST(CompareWithBaseline, ExactMetricChangesAreReported) {
    Baseline baseline = from_run(sample_run(), false);
    result::RunResult run = sample_run();
    result::CaseResult& basic = case_named(run, "tri/basic");
    basic.builds[0].acceleration_structure_size += 64;
    basic.metrics["compaction_ratio:blas0"] = std::nextafter(0.625, 1.0);
    basic.metrics["blas_build_triangles_per_second:blas0"] *= 0.5;  // timing-derived: not exact
    basic.builds[0].serialized_size = 70000;                        // new
    Comparison comparison = compare_with_baseline(baseline, run);
    ASSERT_EQ(comparison.changes.size(), 3u);
    std::map<std::string, Change> by_item;
    for (const Change& change : comparison.changes) by_item[change.item] = change;
    const Change& size = by_item.at("build:blas0:acceleration_structure_size");
    EXPECT_EQ(size.kind, ChangeKind::exact_metric_changed);
    EXPECT_EQ(size.case_name, "tri/basic");
    EXPECT_EQ(size.baseline_value, "65536");
    EXPECT_EQ(size.current_value, "65600");
    EXPECT_TRUE(size.regressed);
    EXPECT_EQ(by_item.at("compaction_ratio:blas0").kind, ChangeKind::exact_metric_changed);
    EXPECT_EQ(by_item.at("build:blas0:serialized_size").kind, ChangeKind::exact_metric_added);
    EXPECT_FALSE(by_item.at("build:blas0:serialized_size").regressed);
    EXPECT_TRUE(comparison.regressed);

    CompareOptions lenient;
    lenient.exact_metric_changes_regress = false;
    EXPECT_FALSE(compare_with_baseline(baseline, run, lenient).regressed);
}

TEST(CompareWithBaseline, CorrectnessChanges) {
    Baseline baseline = from_run(sample_run(), false);
    result::RunResult run = sample_run();
    case_named(run, "tri/basic").verdict = Verdict::failed;
    case_named(run, "rt/known-bug").verdict = Verdict::passed;  // raw: expected to fail
    run.cases.erase(run.cases.begin() + 1);                     // tri/skipped missing
    result::CaseResult added = passing_case();
    added.name = "tri/new";
    added.verdict = Verdict::error;
    run.cases.push_back(added);

    Comparison comparison = compare_with_baseline(baseline, run);
    std::map<std::string, Change> by_case;
    for (const Change& change : comparison.changes)
        if (change.item.empty()) by_case[change.case_name] = change;
    EXPECT_EQ(by_case.at("tri/basic").kind, ChangeKind::verdict_changed);
    EXPECT_EQ(by_case.at("tri/basic").current_value, "failed");
    EXPECT_TRUE(by_case.at("tri/basic").regressed);
    EXPECT_EQ(by_case.at("rt/known-bug").current_value, "unexpected_pass");
    EXPECT_FALSE(by_case.at("rt/known-bug").regressed);
    EXPECT_EQ(by_case.at("tri/skipped").kind, ChangeKind::case_missing);
    EXPECT_FALSE(by_case.at("tri/skipped").regressed);
    EXPECT_FALSE(is_informative(ChangeKind::case_missing));
    EXPECT_EQ(by_case.at("tri/new").kind, ChangeKind::case_added);
    EXPECT_TRUE(by_case.at("tri/new").regressed);
    EXPECT_TRUE(comparison.regressed);

    // Only the expected-failure flip, with options that make it count.
    result::RunResult flip = sample_run();
    case_named(flip, "rt/known-bug").verdict = Verdict::passed;
    EXPECT_FALSE(compare_with_baseline(baseline, flip).regressed);
    CompareOptions strict;
    strict.unexpected_pass_regresses = true;
    strict.missing_cases_regress = true;
    EXPECT_TRUE(compare_with_baseline(baseline, flip, strict).regressed);

    // A case that warned where it passed is a change, not a regression.
    result::RunResult warned = sample_run();
    case_named(warned, "tri/basic").verdict = Verdict::warned;
    Comparison warned_comparison = compare_with_baseline(baseline, warned);
    ASSERT_EQ(warned_comparison.changes.size(), 1u);
    EXPECT_EQ(warned_comparison.changes.front().current_value, "warned");
    EXPECT_FALSE(warned_comparison.regressed);
}

// A baseline of three runs whose medians scatter by a few percent: a rerun within that scatter is
// unchanged, 40% slower is a regression, and half the time an improvement.
Baseline three_run_baseline() {
    const result::RunResult first = rerun_of(sample_run(), "r1", 21, 1.00);
    return from_runs({first, rerun_of(first, "r2", 22, 1.03), rerun_of(first, "r3", 23, 0.98)}, false);
}

TEST(CompareWithBaseline, SlowdownBeyondTheRunToRunNoiseIsARegression) {
    const Baseline baseline = three_run_baseline();
    result::RunResult run = rerun_of(sample_run(), "now", 24, 1.40);
    Comparison comparison = compare_with_baseline(baseline, run);
    ASSERT_EQ(comparison.changes.size(), 1u);
    const Change change = comparison.changes.front();
    EXPECT_EQ(change.kind, ChangeKind::timing_regression);
    EXPECT_EQ(change.item, "blas_build:blas0");
    ASSERT_TRUE(change.timing.has_value());
    EXPECT_NEAR(change.timing->relative_change, 0.40, 0.06);
    EXPECT_GT(change.timing->ci_low, 0.0);
    EXPECT_LT(change.timing->p_value, 0.01);
    EXPECT_EQ(change.timing->baseline_runs, 3u);
    EXPECT_TRUE(comparison.regressed);
    EXPECT_EQ(comparison.regressions, 1u);
    EXPECT_EQ(describe(change).rfind("timing_regression tri/basic [blas_build:blas0]: median", 0), 0u)
        << describe(change);
    EXPECT_NE(describe(change).find("(3 runs)"), std::string::npos) << describe(change);

    // Within the scatter of the baseline's runs: no change.
    EXPECT_TRUE(compare_with_baseline(baseline, rerun_of(sample_run(), "now", 25, 1.02)).changes.empty());

    // Faster is an improvement, not a regression.
    Comparison faster = compare_with_baseline(baseline, rerun_of(sample_run(), "now", 26, 0.5));
    ASSERT_EQ(faster.changes.size(), 1u);
    EXPECT_EQ(faster.changes.front().kind, ChangeKind::timing_improvement);
    EXPECT_FALSE(faster.regressed);
    EXPECT_EQ(faster.improvements, 1u);

    // A case's own threshold replaces the device class's.
    CompareOptions lenient;
    lenient.case_thresholds["tri/basic"] = 0.5;
    EXPECT_FALSE(compare_with_baseline(baseline, run, lenient).regressed);
}

TEST(RecordChanges, RegressionsBecomeTheCasesVerdictAndItsChanges) {
    const Baseline baseline = three_run_baseline();
    result::RunResult run = rerun_of(sample_run(), "now", 24, 1.40);
    const Comparison comparison = compare_with_baseline(baseline, run);
    record_changes(comparison, baseline, run);
    const result::CaseResult& basic = case_named(run, "tri/basic");
    EXPECT_EQ(basic.verdict, Verdict::regressed);
    ASSERT_EQ(basic.changes.size(), 1u);
    const result::MetricChange& change = basic.changes.front();
    EXPECT_EQ(change.metric, "blas_build:blas0");
    EXPECT_TRUE(change.regression);
    EXPECT_EQ(change.model, "run-to-run noise");
    EXPECT_NE(change.against.find("(3 runs)"), std::string::npos) << change.against;
    EXPECT_NEAR(change.relative_change, 0.40, 0.06);
    EXPECT_LT(change.ci_low, change.relative_change);
    EXPECT_GT(change.ci_high, change.relative_change);
    EXPECT_DOUBLE_EQ(change.confidence, 0.99);
    EXPECT_DOUBLE_EQ(change.threshold, measure::gpu_threshold);
    EXPECT_TRUE(result::fails_run(basic.verdict));
    EXPECT_EQ(case_named(run, "tri/skipped").verdict, Verdict::skipped);
    // A baseline made of the regressed run stores what the case was before the comparison.
    EXPECT_EQ(stored_verdict(basic), Verdict::passed);
}

TEST(CompareWithBaseline, OtherDeviceIsReported) {
    Baseline baseline = from_run(sample_run(), false);
    result::RunResult run = sample_run();
    run.device.baseline_key = "test-gpu-1.2.4";
    Comparison comparison = compare_with_baseline(baseline, run);
    ASSERT_FALSE(comparison.changes.empty());
    EXPECT_EQ(comparison.changes.front().kind, ChangeKind::device_changed);
    EXPECT_EQ(comparison.changes.front().current_value, "test-gpu-1.2.4");
    EXPECT_FALSE(comparison.regressed);
}

}  // namespace
}  // namespace asb::baseline
