// The campaign against a fake device with two bugs of one symptom: both are found, each shrunk
// once and told apart by the features its reproducer needs, failures of a found bug are counted
// against it, the same seed gives the same findings, and a known bug is recognized.
#include <gtest/gtest.h>

#include "fake_oracle.hpp"
#include "fuzz/campaign.hpp"
#include "model/case_writer.hpp"

using namespace asb;

namespace {

bool either_bug(const model::Case& c) {
    return fuzz_test::first_vertex_bug(c) || fuzz_test::rgba16_transform_bug(c);
}

fuzz::CaseRunner fake_runner(uint64_t& calls) {
    return [&calls](const std::vector<model::Case>& cases, const std::function<bool(const result::CaseResult&)>& stop_at) {
        ++calls;
        std::vector<result::CaseResult> out;
        for (const auto& c : cases) {
            out.push_back(fuzz_test::fake_result(c, either_bug));
            if (stop_at && stop_at(out.back())) break;
        }
        return out;
    };
}

fuzz::CampaignOptions options() {
    fuzz::CampaignOptions o;
    o.seed = 1;
    o.max_cases = 300;
    return o;
}

}  // namespace

TEST(FuzzCampaign, TwoBugsOneSymptomTwoFindings) {
    uint64_t calls = 0;
    const auto result = fuzz::run_campaign(options(), fake_runner(calls));
    EXPECT_EQ(result.cases_run, 300u);
    std::string signatures;
    for (const auto& f : result.findings) signatures += to_string(f.signature) + "\n";
    ASSERT_EQ(result.findings.size(), 2u) << signatures;
    std::set<std::set<std::string>> needs;
    uint64_t occurrences = 0;
    for (const auto& f : result.findings) {
        EXPECT_EQ(f.signature.symptom.rule, "R5.5 closest hit");
        EXPECT_EQ(f.after.rays, 1u);
        EXPECT_EQ(f.after.primitives, 1u);
        EXPECT_EQ(f.after.instances, 1u);
        EXPECT_TRUE(fuzz::shows(f.reproducer_result, f.signature.symptom));
        EXPECT_EQ(f.reproducer.name, "fuzz.seed_" + std::to_string(f.seed));
        needs.insert(fuzz::distinctive_features(f.signature.features));
        occurrences += f.occurrences;
    }
    EXPECT_TRUE(std::any_of(needs.begin(), needs.end(), [](const auto& s) { return s.contains("first_vertex"); }));
    EXPECT_TRUE(needs.contains({"geometry_transform", "vertex_format:r16g16b16a16_sfloat"}));
    EXPECT_EQ(occurrences, result.cases_failed);  // every failing case is counted against a finding
}

TEST(FuzzCampaign, SameSeedSameFindings) {
    uint64_t calls = 0;
    const auto a = fuzz::run_campaign(options(), fake_runner(calls));
    const auto b = fuzz::run_campaign(options(), fake_runner(calls));
    ASSERT_EQ(a.findings.size(), b.findings.size());
    for (size_t i = 0; i < a.findings.size(); ++i) {
        EXPECT_EQ(a.findings[i].seed, b.findings[i].seed);
        EXPECT_EQ(a.findings[i].signature, b.findings[i].signature);
        EXPECT_EQ(model::case_to_json_text(a.findings[i].reproducer), model::case_to_json_text(b.findings[i].reproducer));
    }
}

TEST(FuzzCampaign, KnownBugIsRecognized) {
    auto o = options();
    fuzz::KnownFailure k;
    k.case_name = "api.range_first_vertex";
    fuzz::Symptom s;
    s.verdict = "failed";
    s.rule = "R5.5 closest hit";
    s.stage = "closest_hit";
    s.field = "primitive";
    s.outcome = "miss";
    s.api = "ray_query";  // the API does not matter
    k.symptoms = {s};
    k.features = {"first_vertex", "indexed", "index_type:uint16", "primitive_offset", "geometry_transform"};
    o.known = {k};
    uint64_t calls = 0;
    const auto result = fuzz::run_campaign(o, fake_runner(calls));
    ASSERT_EQ(result.findings.size(), 2u);
    for (const auto& f : result.findings) {
        const bool first_vertex = fuzz::distinctive_features(f.signature.features).contains("first_vertex");
        EXPECT_EQ(f.known_as.has_value(), first_vertex);
    }
}

// A build from the wrong vertices misses, hits another primitive or hits where nothing may be hit,
// as the wrong triangles happen to lie (docs/fuzzing.md, seeds 2003, 2005, 2023): for a known bug
// these are one symptom, while the features still keep other bugs apart.
TEST(FuzzCampaign, WrongCommittedOutcomesAreOneKnownSymptom) {
    fuzz::Symptom missed{"failed", "R5.5 miss", "record", "outcome", "miss", "pipeline"};
    fuzz::KnownFailure k{"api.range_first_vertex", "double shift", {missed}, {"first_vertex", "indexed", "primitive_count"}};
    fuzz::Signature other_primitive{{"failed", "R5.5 closest hit", "closest_hit", "primitive", "value", "pipeline"},
                                    {"api:pipeline", "first_vertex", "primitive_count"}};
    fuzz::Signature hit_instead{{"failed", "R5.5 closest hit", "closest_hit", "primitive", "hit", "ray_query"},
                                {"first_vertex", "indexed"}};
    EXPECT_EQ(fuzz::match_known(other_primitive, {k}), "api.range_first_vertex");
    EXPECT_EQ(fuzz::match_known(hit_instead, {k}), "api.range_first_vertex");
    // A feature the known case lacks: another bug with the same symptom.
    auto snorm = other_primitive;
    snorm.features.insert("vertex_format:r16g16_snorm");
    EXPECT_FALSE(fuzz::match_known(snorm, {k}));
    // Another symptom than a wrong committed outcome is not folded in.
    fuzz::Signature t_only{{"failed", "R1.2 hit t", "closest_hit", "t", "value", "pipeline"}, {"first_vertex"}};
    EXPECT_FALSE(fuzz::match_known(t_only, {k}));
    fuzz::Signature miss_shader{{"failed", "R5.5 miss", "miss", "invocations", "value", "pipeline"}, {"first_vertex"}};
    EXPECT_FALSE(fuzz::match_known(miss_shader, {k}));
    // And a crash is not a wrong outcome.
    fuzz::Signature crashed{{"crashed", "R5.5 miss", "record", "outcome", "miss", "pipeline"}, {"first_vertex"}};
    EXPECT_FALSE(fuzz::match_known(crashed, {k}));
}

TEST(FuzzCampaign, TimeBudgetStopsIt) {
    auto o = options();
    o.max_cases = 0;
    o.seconds = 0.2;
    uint64_t calls = 0;
    const auto result = fuzz::run_campaign(o, fake_runner(calls));
    EXPECT_GT(result.cases_run, 0u);
    EXPECT_LT(result.seconds, 30.0);
}

TEST(FuzzSignature, ReasonsOfOneRuleAreOneSymptom) {
    result::CaseResult a, b, c;
    a.verdict = b.verdict = c.verdict = result::Verdict::failed;
    a.reason = "serialization header of b0 violates R7.6; 1 mismatch(es): driverUUID";
    b.reason = "serialization header of tris violates R7.6; 3 mismatch(es): driverUUID";
    c.reason = "validation: 2 message(s)";
    const auto sa = fuzz::symptom_of(a), sb = fuzz::symptom_of(b), sc = fuzz::symptom_of(c);
    ASSERT_TRUE(sa && sb && sc);
    EXPECT_EQ(*sa, *sb);
    EXPECT_EQ(sa->rule, "R7.6 serialization header");
    EXPECT_NE(*sa, *sc);
    EXPECT_TRUE(fuzz::shows(b, *sa));
    result::CaseResult passed;
    passed.verdict = result::Verdict::passed;
    EXPECT_FALSE(fuzz::symptom_of(passed));
}
