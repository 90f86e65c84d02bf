#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "model/case_files.hpp"
#include "model/case_loader.hpp"
#include "model/case_writer.hpp"
#include "load_messages.hpp"

namespace {

namespace fs = std::filesystem;
using namespace asb::model;

// Every case file under `dir` (scene pieces and the schema excepted).
std::vector<fs::path> case_files(const fs::path& dir) {
    return asb::model::discover_case_files(dir);
}

void expect_round_trip(const fs::path& file) {
    SCOPED_TRACE(file.string());
    const LoadResult first = load_case_file(file);
    ASSERT_TRUE(first.value) << all_messages(first);
    const std::string text = case_to_json_text(*first.value);
    const LoadResult second = load_case_text(text, first.value->file, file.parent_path());
    ASSERT_TRUE(second.value) << all_messages(second) << "\nwritten text:\n" << text;
    EXPECT_EQ(case_to_json_text(*second.value), text);
    // NaN positions compare unequal to themselves; the text comparison above covers them.
    // The loader's warnings name places in the text, which the writer moves: the same many.
    if (text.find("\"nan\"") == std::string::npos) {
        Case a = *first.value, b = *second.value;
        EXPECT_EQ(a.load_warnings.size(), b.load_warnings.size());
        a.load_warnings.clear();
        b.load_warnings.clear();
        EXPECT_TRUE(a == b) << text;
    }
}

TEST(RoundTrip, EveryCaseInTheCasesFolder) {
    const auto files = case_files(ASBENCH_CASES_DIR);
    // Every tier's folder is there (README, "Tiers and cases": 47 quick, 93 stress, 4 full and
    // 11 perf cases when this was written): an empty or half-found folder must not pass.
    std::map<std::string, size_t> by_tier;
    for (const auto& file : files) {
        expect_round_trip(file);
        ++by_tier[fs::relative(file, ASBENCH_CASES_DIR).begin()->string()];
    }
    EXPECT_GE(files.size(), 150u);
    EXPECT_GE(by_tier["quick"], 40u);
    EXPECT_GE(by_tier["stress"], 90u);
    EXPECT_GE(by_tier["full"], 4u);
    EXPECT_GE(by_tier["perf"], 10u);
}

TEST(RoundTrip, EveryGoodTestCase) {
    const auto files = case_files(fs::path(ASBENCH_MODEL_TEST_DIR) / "good_cases");
    ASSERT_GE(files.size(), 3u);
    for (const auto& file : files) expect_round_trip(file);
}

TEST(RoundTrip, ModelsDifferingInOneFieldAreNotEqual) {
    const LoadResult loaded =
        load_case_file(fs::path(ASBENCH_MODEL_TEST_DIR) / "good_cases" / "updates_and_frames.json");
    ASSERT_TRUE(loaded.value) << all_messages(loaded);
    Case changed = *loaded.value;
    EXPECT_TRUE(changed == *loaded.value);
    ASSERT_FALSE(changed.tlas.frames.empty());
    changed.tlas.frames[0].motion->params["degrees"] += 1;
    EXPECT_FALSE(changed == *loaded.value);
    const LoadResult reloaded = load_case_text(case_to_json_text(changed), changed.file, ".");
    ASSERT_TRUE(reloaded.value) << all_messages(reloaded);
    EXPECT_TRUE(*reloaded.value == changed);
}

TEST(RoundTrip, FloatsSurviveExactly) {
    const LoadResult loaded = load_case_text(R"({"name": "f",
      "geometries": [{"name": "t", "positions": [[0.1, 1e-38, 3.4028234e38], [-0.3333333, 16777217, 1e-45], [0, 1, 0]]}]})",
                                             "f.json", ".");
    ASSERT_TRUE(loaded.value) << all_messages(loaded);
    const LoadResult again = load_case_text(case_to_json_text(*loaded.value), "f.json", ".");
    ASSERT_TRUE(again.value) << all_messages(again);
    EXPECT_TRUE(*loaded.value == *again.value);
}

}  // namespace
