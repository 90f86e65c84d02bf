// The shrinker against fake oracles: a case with a (fake) bug shrinks to one instance, one
// primitive and one ray that still show it, every candidate judged is valid, and what the bug
// needs stays while everything else goes.
#include <gtest/gtest.h>

#include "fake_oracle.hpp"
#include "fuzz/campaign.hpp"
#include "fuzz/generate.hpp"
#include "fuzz/shrink.hpp"
#include "fuzz/signature.hpp"

using namespace asb;

namespace {

// The first seed whose case shows the bug and is not small already.
template <typename Bug>
model::Case failing_case(Bug&& bug) {
    for (uint64_t seed = 1;; ++seed) {
        auto c = fuzz::generate_case(seed);
        const auto n = fuzz::case_counts(c);
        if (bug(c) && n.instances > 1 && n.rays > 3 && n.primitives > 3) return c;
    }
}

template <typename Bug>
model::Case shrink_with(const model::Case& c, Bug&& bug, fuzz::ShrinkStats& stats) {
    const fuzz::Judge judge = [&](const std::vector<model::Case>& candidates) {
        std::vector<bool> out;
        for (const auto& candidate : candidates) {
            EXPECT_TRUE(fuzz::loads_back(candidate)) << candidate.name;
            out.push_back(fuzz_test::fake_result(candidate, bug).verdict == result::Verdict::failed);
        }
        return out;
    };
    return fuzz::shrink(c, judge, {}, stats);
}

}  // namespace

TEST(FuzzShrink, FirstVertexBugShrinksToOneOfEach) {
    const auto original = failing_case(fuzz_test::first_vertex_bug);
    fuzz::ShrinkStats stats;
    const auto shrunk = shrink_with(original, fuzz_test::first_vertex_bug, stats);
    EXPECT_TRUE(fuzz_test::first_vertex_bug(shrunk));
    EXPECT_TRUE(fuzz::loads_back(shrunk));
    const auto n = fuzz::case_counts(shrunk);
    EXPECT_EQ(n.instances, 1u);
    EXPECT_EQ(n.geometries, 1u);
    EXPECT_EQ(n.primitives, 1u);
    EXPECT_EQ(n.batches, 1u);
    EXPECT_EQ(n.rays, 1u);
    EXPECT_GT(stats.steps_taken, 0u);
    EXPECT_FALSE(stats.budget_exhausted);
    // What the bug needs and nothing else that says what a bug needs.
    const auto needed = fuzz::distinctive_features(fuzz::case_features(shrunk));
    EXPECT_TRUE(needed.contains("first_vertex"));
    for (const auto& f : needed) EXPECT_TRUE(f == "first_vertex" || f == "indexed" || f == "index_type:uint16") << f;
}

TEST(FuzzShrink, KeepsEveryFeatureTheBugNeeds) {
    const auto original = failing_case(fuzz_test::rgba16_transform_bug);
    fuzz::ShrinkStats stats;
    const auto shrunk = shrink_with(original, fuzz_test::rgba16_transform_bug, stats);
    EXPECT_TRUE(fuzz_test::rgba16_transform_bug(shrunk));
    EXPECT_EQ(fuzz::distinctive_features(fuzz::case_features(shrunk)),
              (std::set<std::string>{"geometry_transform", "vertex_format:r16g16b16a16_sfloat"}));
    const auto n = fuzz::case_counts(shrunk);
    EXPECT_EQ(n.primitives, 1u);
    EXPECT_EQ(n.rays, 1u);
}

TEST(FuzzShrink, NothingToShrinkWhenTheJudgeSaysNo) {
    const auto original = fuzz::generate_case(5);
    fuzz::ShrinkStats stats;
    const auto shrunk = fuzz::shrink(
        original, [](const std::vector<model::Case>& c) { return std::vector<bool>(c.size(), false); }, {}, stats);
    EXPECT_EQ(shrunk, original);
    EXPECT_EQ(stats.steps_taken, 0u);
    EXPECT_GT(stats.candidates_judged, 0u);
}

TEST(FuzzShrink, BudgetIsHonoured) {
    const auto original = failing_case(fuzz_test::first_vertex_bug);
    fuzz::ShrinkOptions options;
    options.max_candidates = 5;
    fuzz::ShrinkStats stats;
    const fuzz::Judge judge = [](const std::vector<model::Case>& c) { return std::vector<bool>(c.size(), false); };
    fuzz::shrink(original, judge, options, stats);
    EXPECT_LE(stats.candidates_judged, 5u);
    EXPECT_TRUE(stats.budget_exhausted);
}

TEST(FuzzShrink, CandidatesAreValidAndSmaller) {
    for (uint64_t seed = 1; seed <= 40; ++seed) {
        const auto c = fuzz::generate_case(seed);
        const auto limit = fuzz::case_complexity(c);
        for (const auto& candidate : fuzz::shrink_candidates(c)) {
            EXPECT_TRUE(fuzz::loads_back(candidate)) << "seed " << seed;
            EXPECT_LT(fuzz::case_complexity(candidate), limit) << "seed " << seed;
        }
    }
}
