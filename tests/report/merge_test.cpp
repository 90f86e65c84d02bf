#include <gtest/gtest.h>

#include <stdexcept>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using result::Verdict;
using testing::make_case;

result::RunResult shard(const std::string& run_id, const std::string& started, double duration,
                        std::vector<std::string> case_names) {
    result::RunResult run;
    run.run_id = run_id;
    run.started_utc = started;
    run.duration_seconds = duration;
    run.command_line = "asbench run --shard " + run_id;
    run.asbench_version = "0.1.0";
    run.device.name = "llvmpipe";
    run.device.driver_version = "25.0.1";
    run.device.driver_uuid = "abcd";
    for (const auto& name : case_names) run.cases.push_back(make_case(name, "smoke", Verdict::passed));
    return run;
}

std::string error_of(const std::vector<result::RunResult>& shards) {
    try {
        merge_runs(shards);
    } catch (const std::invalid_argument& error) {
        return error.what();
    }
    return "";
}

TEST(MergeRuns, ConcatenatesAndSortsCasesByName) {
    const auto merged = merge_runs({shard("s2", "2024-05-01T12:00:10Z", 20, {"zeta", "beta"}),
                                    shard("s1", "2024-05-01T12:00:00Z", 5, {"gamma", "alpha"})});
    ASSERT_EQ(merged.cases.size(), 4u);
    EXPECT_EQ(merged.cases[0].name, "alpha");
    EXPECT_EQ(merged.cases[1].name, "beta");
    EXPECT_EQ(merged.cases[2].name, "gamma");
    EXPECT_EQ(merged.cases[3].name, "zeta");
    // The earliest shard names the run; the duration spans 12:00:00 to 12:00:30.
    EXPECT_EQ(merged.run_id, "s1");
    EXPECT_EQ(merged.started_utc, "2024-05-01T12:00:00Z");
    EXPECT_DOUBLE_EQ(merged.duration_seconds, 30.0);
    EXPECT_EQ(merged.command_line, "asbench run --shard s2\nasbench run --shard s1");
    EXPECT_TRUE(merged.complete);
    EXPECT_EQ(merged.device.name, "llvmpipe");
}

TEST(MergeRuns, FractionalSecondsAndUnreadableTimes) {
    auto merged = merge_runs({shard("a", "2024-05-01T12:00:00.5Z", 1, {"x"}),
                              shard("b", "2024-05-01T12:00:02.25+00:00", 1, {"y"})});
    EXPECT_DOUBLE_EQ(merged.duration_seconds, 2.75);
    merged = merge_runs({shard("a", "yesterday", 3, {"x"}), shard("b", "2024-05-01T12:00:02Z", 4, {"y"})});
    EXPECT_DOUBLE_EQ(merged.duration_seconds, 7.0);  // summed when a start cannot be read
    EXPECT_EQ(merged.run_id, "a");
}

TEST(MergeRuns, CompleteOnlyIfEveryShardIs) {
    auto second = shard("s2", "2024-05-01T12:00:10Z", 1, {"b"});
    second.complete = false;
    EXPECT_FALSE(merge_runs({shard("s1", "2024-05-01T12:00:00Z", 1, {"a"}), second}).complete);
}

TEST(MergeRuns, DuplicateCaseIsAnError) {
    const auto message = error_of({shard("s1", "2024-05-01T12:00:00Z", 1, {"a", "dup"}),
                                   shard("s2", "2024-05-01T12:00:01Z", 1, {"dup"})});
    EXPECT_NE(message.find("case \"dup\" is in shard 0 and in shard 1"), std::string::npos) << message;
}

TEST(MergeRuns, DeviceIdentityMustMatch) {
    auto other = shard("s2", "2024-05-01T12:00:01Z", 1, {"b"});
    other.device.driver_uuid = "ffff";
    const auto message = error_of({shard("s1", "2024-05-01T12:00:00Z", 1, {"a"}), other});
    EXPECT_NE(message.find("merge: shard 1 (s2) ran on"), std::string::npos) << message;
    auto version = shard("s3", "2024-05-01T12:00:02Z", 1, {"c"});
    version.asbench_version = "0.2.0";
    EXPECT_NE(error_of({shard("s1", "2024-05-01T12:00:00Z", 1, {"a"}), version}).find("asbench 0.2.0"),
              std::string::npos);
}

TEST(MergeRuns, NoShardsIsAnError) {
    EXPECT_THROW(merge_runs({}), std::invalid_argument);
}

TEST(MergeRuns, OneShardKeepsEverything) {
    const auto run = testing::make_full_run();
    auto merged = merge_runs({run});
    auto sorted = run;
    std::sort(sorted.cases.begin(), sorted.cases.end(),
              [](const auto& a, const auto& b) { return a.name < b.name; });
    testing::expect_same_run(sorted, merged);
}

}  // namespace
}  // namespace asb::report
