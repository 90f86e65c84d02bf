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
    EXPECT_NE(message.find("case \"dup\" is in input 1 (s1) and in input 2 (s2)"), std::string::npos) << message;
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

result::RunResult part(uint32_t index, uint32_t count, std::vector<std::string> case_names) {
    auto run = shard("p" + std::to_string(index), "2024-05-01T12:00:0" + std::to_string(index) + "Z", 1,
                     std::move(case_names));
    run.asbench_commit = "0123abc";
    run.shard = result::ShardManifest{index, count, 5, "digest-of-five-cases"};
    return run;
}

TEST(MergeRuns, ManifestsMakeOneWhole) {
    std::vector<std::string> notes;
    const auto whole = merge_runs({part(1, 2, {"b", "d"}), part(0, 2, {"a", "c", "e"})}, &notes);
    EXPECT_TRUE(whole.complete);
    EXPECT_TRUE(notes.empty());
    EXPECT_EQ(whole.cases.size(), 5u);
    EXPECT_EQ(whole.asbench_commit, "0123abc");
}

TEST(MergeRuns, AMissingShardMakesTheMergeIncompleteAndIsNamed) {
    std::vector<std::string> notes;
    const auto merged = merge_runs({part(0, 3, {"a", "d"}), part(2, 3, {"c"})}, &notes);
    EXPECT_FALSE(merged.complete);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("2 of 3 shards: shard(s) 1 missing"), std::string::npos) << notes[0];
}

TEST(MergeRuns, ShardsOfOtherSelectionsBuildsOrSplitsAreRefused) {
    auto other_selection = part(1, 2, {"b"});
    other_selection.shard->selection_digest = "another";
    EXPECT_NE(error_of({part(0, 2, {"a"}), other_selection}).find("shards of different selections"),
              std::string::npos);
    auto other_build = part(1, 2, {"b"});
    other_build.asbench_commit = "fedcba9";
    EXPECT_NE(error_of({part(0, 2, {"a"}), other_build}).find("commit fedcba9"), std::string::npos);
    auto other_split = part(1, 3, {"b"});
    EXPECT_NE(error_of({part(0, 2, {"a"}), other_split}).find("into 3 shards"), std::string::npos);
    EXPECT_NE(error_of({part(0, 2, {"a"}), part(0, 2, {"b"})}).find("given twice"), std::string::npos);
    auto whole_run = shard("w", "2024-05-01T12:00:05Z", 1, {"z"});
    EXPECT_NE(error_of({part(0, 2, {"a"}), whole_run}).find("not shards"), std::string::npos);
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
