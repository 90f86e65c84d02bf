// The stress tier (cases/stress, written by scripts/stress-cases): every file loads, is a stress
// point of the stress tier, round-trips through the writer with its stress point, builds a scene
// (generators and aimed rays succeed), and the files agree with what the script writes. Also the
// loader's checks of the "stress" key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "model/case_loader.hpp"
#include "model/case_writer.hpp"
#include "scene/scene.hpp"

namespace {

namespace fs = std::filesystem;
using asb::model::Case;
using asb::model::load_case_file;
using asb::model::load_case_text;

std::vector<fs::path> stress_files() {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(ASBENCH_STRESS_CASES_DIR))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string errors_of(const asb::model::LoadResult& result) {
    std::string text;
    for (const auto& d : result.errors) text += asb::model::format_diagnostic(d) + "\n";
    return text;
}

TEST(StressCases, EveryFileLoadsAsAStressPointOfTheStressTier) {
    const auto files = stress_files();
    ASSERT_GE(files.size(), 40u);
    std::set<std::pair<std::string, double>> points;
    size_t ci = 0;
    for (const auto& file : files) {
        const auto loaded = load_case_file(file);
        ASSERT_TRUE(loaded.value) << errors_of(loaded);
        const Case& c = *loaded.value;
        EXPECT_EQ(c.tier, asb::model::Tier::stress) << file;
        EXPECT_EQ(file.stem().string(), c.name);
        ASSERT_TRUE(c.stress) << file << " has no stress point";
        EXPECT_TRUE(points.insert({c.stress->series, c.stress->x}).second)
            << file << " repeats stress point " << c.stress->series << " " << c.stress->x;
        // The CI subset is selected by one glob on names; its tag says the same.
        const bool named_ci = c.name.rfind("stress.ci.", 0) == 0;
        const bool tagged_ci = std::find(c.tags.begin(), c.tags.end(), "ci") != c.tags.end();
        EXPECT_EQ(named_ci, tagged_ci) << c.name;
        ci += named_ci;
    }
    EXPECT_GT(ci, 0u);
    EXPECT_LT(ci, files.size());
}

TEST(StressCases, EveryFileRoundTripsThroughTheWriterWithItsStressPoint) {
    for (const auto& file : stress_files()) {
        const auto loaded = load_case_file(file);
        ASSERT_TRUE(loaded.value) << errors_of(loaded);
        const std::string text = asb::model::case_to_json_text(*loaded.value);
        const auto again = load_case_text(text, loaded.value->file, file.parent_path());
        ASSERT_TRUE(again.value) << errors_of(again) << text;
        // Compared as written text: boxes with minX = NaN make the models unequal under ==.
        EXPECT_EQ(asb::model::case_to_json_text(*again.value), text) << file;
        EXPECT_EQ(again.value->stress, loaded.value->stress) << file;
    }
}

TEST(StressCases, EveryFileBuildsItsScene) {
    for (const auto& file : stress_files()) {
        const auto loaded = load_case_file(file);
        ASSERT_TRUE(loaded.value) << errors_of(loaded);
        try {
            const auto scene = asb::scene::build_scene(*loaded.value, file.parent_path());
            size_t rays = 0;
            for (const auto& batch : scene.batches) rays += batch.rays.size();
            EXPECT_GT(rays, 0u) << file;
        } catch (const asb::scene::SceneError& e) {
            ADD_FAILURE() << file << ": " << e.pointer << ": " << e.message;
        }
    }
}

TEST(StressCases, FilesAreWhatTheScriptWrites) {
    const std::string command = std::string("python3 ") + ASBENCH_SOURCE_DIR +
                                "/scripts/stress-cases --check --out " + ASBENCH_STRESS_CASES_DIR;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

asb::model::LoadResult load_with_stress(const std::string& stress_json) {
    const std::string text =
        R"({"geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
 "ray_batches": [{"rays": [{"origin": [0.2, 0.2, 1]}]}], "stress": )" +
        stress_json + "}";
    return load_case_text(text, "stress_key.json", ".");
}

TEST(StressKey, ReadsSeriesAndX) {
    const auto loaded = load_with_stress(R"({"series": "offset_baked", "x": 1e5})");
    ASSERT_TRUE(loaded.value) << errors_of(loaded);
    ASSERT_TRUE(loaded.value->stress);
    EXPECT_EQ(loaded.value->stress->series, "offset_baked");
    EXPECT_EQ(loaded.value->stress->x, 1e5);
}

TEST(StressKey, ReadsThePrecisionClass) {
    const auto loaded = load_with_stress(
        R"({"series": "s", "x": 2, "precision_ulps": {"t": 16, "object_ray": 8.5, "matrices": 4}})");
    ASSERT_TRUE(loaded.value) << errors_of(loaded);
    const auto& p = loaded.value->stress->precision_ulps;
    EXPECT_EQ(p.t, 16.0);
    EXPECT_FALSE(p.barycentrics);
    EXPECT_EQ(p.object_ray, 8.5);
    EXPECT_EQ(p.matrices, 4.0);
    EXPECT_TRUE(load_with_stress(R"({"series": "s", "x": 2})").value->stress->precision_ulps.empty());
}

// A precision class belongs to a series: every case of it states the same thresholds, and the
// instance-offset series has one for each group (docs/oracle.md, R2.4).
TEST(StressCases, EverySeriesStatesOnePrecisionClass) {
    std::map<std::string, std::pair<asb::model::PrecisionThresholds, std::string>> classes;
    for (const auto& file : stress_files()) {
        const auto loaded = load_case_file(file);
        ASSERT_TRUE(loaded.value) << errors_of(loaded);
        const auto& point = *loaded.value->stress;
        const auto [it, first] = classes.try_emplace(point.series, point.precision_ulps, file.filename().string());
        EXPECT_EQ(it->second.first, point.precision_ulps)
            << file.filename() << " and " << it->second.second << " are of series " << point.series;
    }
    ASSERT_TRUE(classes.count("offset_instance"));
    const auto& instance = classes.at("offset_instance").first;
    EXPECT_TRUE(instance.t && instance.barycentrics && instance.object_ray && instance.matrices);
}

TEST(StressKey, AbsentMeansNoStressPoint) {
    const auto loaded =
        load_case_text(R"({"geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
 "ray_batches": [{"rays": [{"origin": [0.2, 0.2, 1]}]}]})",
                       "plain.json", ".");
    ASSERT_TRUE(loaded.value) << errors_of(loaded);
    EXPECT_FALSE(loaded.value->stress);
}

TEST(StressKey, RejectsMissingKeysBadNamesNonFiniteXAndUnknownKeys) {
    const std::map<std::string, std::string> bad = {
        {R"({"x": 1})", "/stress"},
        {R"({"series": "s"})", "/stress"},
        {R"({"series": "has space", "x": 1})", "/stress/series"},
        {R"({"series": "s", "x": "inf"})", "/stress/x"},
        {R"({"series": "s", "x": 1, "y": 2})", "/stress/y"},
        {R"([1, 2])", "/stress"},
        {R"({"series": "s", "x": 1, "precision_ulps": {"t": 0}})", "/stress/precision_ulps/t"},
        {R"({"series": "s", "x": 1, "precision_ulps": {"t": -3}})", "/stress/precision_ulps/t"},
        {R"({"series": "s", "x": 1, "precision_ulps": {"t": "inf"}})", "/stress/precision_ulps/t"},
        {R"({"series": "s", "x": 1, "precision_ulps": {"hit_t": 4}})", "/stress/precision_ulps/hit_t"},
        {R"({"series": "s", "x": 1, "precision_ulps": 4})", "/stress/precision_ulps"},
    };
    for (const auto& [json, pointer] : bad) {
        const auto loaded = load_with_stress(json);
        EXPECT_FALSE(loaded.value) << json;
        ASSERT_FALSE(loaded.errors.empty()) << json;
        EXPECT_EQ(loaded.errors.front().pointer, pointer) << json << ": " << errors_of(loaded);
    }
}

}  // namespace
