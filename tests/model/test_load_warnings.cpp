// The padding byte a case chooses, and the loader's warnings where a case's check cannot observe
// what its flags ask for.
#include <gtest/gtest.h>

#include <string>

#include "model/case_loader.hpp"

namespace {

using namespace asb::model;

std::string messages(const std::vector<Diagnostic>& list) {
    std::string out;
    for (const auto& d : list) out += format_diagnostic(d) + "\n";
    return out;
}

LoadResult load(const std::string& geometry_extra, const std::string& batch_extra, const std::string& rest) {
    return load_case_text(R"({"name": "w", "geometries": [{"name": "t", "positions": [[-1,-1,0],[1,-1,0],[0,1,0]])" +
                              geometry_extra + R"(}],
 "ray_batches": [{"generator": {"kind": "ortho_grid"})" + batch_extra + "}]" + rest + "}",
                          "w.json", ".");
}

TEST(PaddingByte, ReadAndChecked) {
    auto result = load(R"(, "padding_byte": 0)", "", "");
    ASSERT_TRUE(result.value) << messages(result.errors);
    EXPECT_EQ(std::get<TriangleGeometry>(result.value->geometries[0].data).padding_byte, 0);
    result = load("", "", "");
    EXPECT_EQ(std::get<TriangleGeometry>(result.value->geometries[0].data).padding_byte, 0x7f);
    result = load(R"(, "padding_byte": 256)", "", "");
    ASSERT_FALSE(result.value);
    EXPECT_NE(messages(result.errors).find("/geometries/0/padding_byte: padding_byte must be at most 255 (one byte)"),
              std::string::npos)
        << messages(result.errors);
}

TEST(LoadWarnings, IgnoringAnyHitNeedsTheLog) {
    const std::string ignore = R"(, "sbt": {"hit_groups": [{"any_hit": true, "any_hit_action": "ignore"}]})";
    auto result = load("", "", ignore);
    ASSERT_TRUE(result.value) << messages(result.errors);
    ASSERT_EQ(result.warnings.size(), 1u) << messages(result.warnings);
    EXPECT_NE(messages(result.warnings)
                  .find("w.json:2:117: warning: /sbt/hit_groups/0/any_hit_action: an any-hit that ignores"),
              std::string::npos)
        << messages(result.warnings);
    ASSERT_EQ(result.value->load_warnings.size(), 1u);
    EXPECT_EQ(result.value->load_warnings[0], format_diagnostic(result.warnings[0]));
    // With the log, or with an any-hit that accepts, nothing to warn about.
    EXPECT_TRUE(load("", "", ignore + R"(, "check": {"probes": ["hit", "any_hit_log"]})").warnings.empty());
    EXPECT_TRUE(load("", "", R"(, "sbt": {"hit_groups": [{"any_hit": true}]})").warnings.empty());
    // An opaque ray needs no log: the any-hit count sees a spurious any-hit (compare.cpp, R5.4).
    EXPECT_TRUE(load("", R"(, "flags": ["opaque"])", R"(, "sbt": {"hit_groups": [{"any_hit": true}]})").warnings.empty());
}

TEST(LoadWarnings, NoDuplicateAnyHitNeedsTheLog) {
    auto result = load(R"(, "flags": ["no_duplicate_any_hit"])", "", R"(, "sbt": {"hit_groups": [{"any_hit": true}]})");
    ASSERT_TRUE(result.value) << messages(result.errors);
    ASSERT_EQ(result.warnings.size(), 1u) << messages(result.warnings);
    EXPECT_NE(messages(result.warnings).find("/geometries/0/flags: the geometry flag no_duplicate_any_hit"),
              std::string::npos)
        << messages(result.warnings);
}

}  // namespace
