// Stated expectations (compare/stated.hpp): checked beside the reference; a device result the
// reference accepts but the statement does not is an oracle disagreement, never a failure.
#include <gtest/gtest.h>

#include "compare/compare.hpp"
#include "compare/stated.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

struct StatedFixture {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
    probes::BatchRecords records;
};

// A 4x4 grid of quads over [0, 4]^2 at z = 0 (custom index 7); ray 0 hits the first quad from
// z = 2 (t = 2), ray 1 misses.
StatedFixture stated_fixture() {
    StatedFixture f;
    f.scene = make_scene({{grid(4, 4, 4.0f)}}, {instance(0, model::identity_3x4, 7)});
    f.scene.sbt.hit_groups = {model::HitGroup{}};
    f.batch = batch({ray({0.25f, 0.75f, 2}, {0, 0, -1}), ray({9, 9, 2}, {0, 0, -1})});
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    f.records = perfect_records(f.expected, f.batch, false, false);
    return f;
}

model::Expectation hit_statement(const probes::HitRecord& h) {
    model::Expectation e;
    e.outcome = model::ExpectedOutcome::hit;
    e.t = 2.0f;
    e.instance = 0;
    e.custom_index = 7;
    e.geometry = 0;
    e.primitive = h.primitive_id;
    e.hit_kind = 0xFE;
    return e;
}

compare::BatchVerdict judge(const StatedFixture& f, const model::BatchExpectations& stated,
                            const probes::BatchRecords& records) {
    compare::CompareOptions o;
    o.stated = &stated;
    return compare::compare_batch(f.expected, f.batch, records, o);
}

TEST(Stated, TrueStatementsHold) {
    StatedFixture f = stated_fixture();
    ASSERT_EQ(f.records.hits[0].outcome, probes::outcome_closest_hit);
    model::BatchExpectations stated;
    stated.rays[0] = hit_statement(f.records.hits[0]);
    model::Expectation miss;
    miss.outcome = model::ExpectedOutcome::miss;
    miss.miss_index = 0;
    stated.rays[1] = miss;
    auto v = judge(f, stated, f.records);
    EXPECT_EQ(v.failures, 0u);
    EXPECT_EQ(v.oracle_disagreements, 0u);
    EXPECT_EQ(v.statements_checked, 2u);
}

TEST(Stated, EachWrongStatementIsAnOracleDisagreement) {
    StatedFixture f = stated_fixture();
    const model::Expectation right = hit_statement(f.records.hits[0]);
    std::vector<std::pair<std::string, std::function<void(model::Expectation&)>>> wrong = {
        {"t", [](model::Expectation& e) { e.t = 2.5f; }},
        {"instance_id", [](model::Expectation& e) { e.instance = 1; }},
        {"custom_index", [](model::Expectation& e) { e.custom_index = 8; }},
        {"geometry_index", [](model::Expectation& e) { e.geometry = 1; }},
        {"primitive_id", [](model::Expectation& e) { e.primitive = *e.primitive + 1; }},
        {"hit_kind", [](model::Expectation& e) { e.hit_kind = 0xFF; }},
        {"outcome", [](model::Expectation& e) { e = {}, e.outcome = model::ExpectedOutcome::miss; }},
        {"any_hit_invocations", [](model::Expectation& e) { e.any_hit_count = model::AnyHitCount{1, true}; }},
        {"miss_shader", [](model::Expectation& e) { e = {}, e.miss_index = 0; }},
    };
    for (const auto& [field, mutate] : wrong) {
        model::BatchExpectations stated;
        stated.rays[0] = right;
        mutate(stated.rays[0]);
        auto v = judge(f, stated, f.records);
        EXPECT_EQ(v.failures, 0u) << field;
        EXPECT_EQ(v.oracle_disagreements, 1u) << field;
        ASSERT_FALSE(v.first_mismatches.empty()) << field;
        EXPECT_EQ(v.first_mismatches[0].rule, compare::rule_oracle_disagreement) << field;
        EXPECT_EQ(v.first_mismatches[0].field, field);
    }
}

TEST(Stated, AWrongDeviceValueStaysAFailure) {
    StatedFixture f = stated_fixture();
    model::BatchExpectations stated;
    stated.every_ray = model::Expectation{};
    stated.rays[0] = hit_statement(f.records.hits[0]);
    probes::BatchRecords bad = f.records;
    bad.hits[0].primitive_id += 1;  // a wrong device value: the reference and the statement both see it
    auto v = judge(f, stated, bad);
    EXPECT_GT(v.failures, 0u);
    EXPECT_EQ(v.oracle_disagreements, 0u);
    EXPECT_EQ(v.failures_by_rule.count(compare::rule_stated_expectation), 1u);
}

TEST(Stated, BatchStatementsApplyToEveryRayAndRaysOverrideThem) {
    model::BatchExpectations stated;
    model::Expectation every;
    every.outcome = model::ExpectedOutcome::hit;
    every.custom_index = 7;
    stated.every_ray = every;
    model::Expectation miss;
    miss.outcome = model::ExpectedOutcome::miss;
    stated.rays[1] = miss;
    EXPECT_EQ(stated.for_ray(0), every);
    const model::Expectation one = stated.for_ray(1);
    EXPECT_EQ(one.outcome, model::ExpectedOutcome::miss);
    EXPECT_FALSE(one.custom_index);  // a miss keeps none of the batch's hit fields

    StatedFixture f = stated_fixture();
    auto v = judge(f, stated, f.records);
    EXPECT_EQ(v.oracle_disagreements, 0u);
    EXPECT_EQ(v.statements_checked, 2u);
}

TEST(Stated, AnyHitCountsExactAndBounded) {
    probes::HitRecord h{};
    h.outcome = probes::outcome_miss;
    h.any_hit_invocations = 2;
    model::Expectation e;
    e.any_hit_count = model::AnyHitCount{2, false};
    EXPECT_TRUE(compare::stated_differences(e, h, false).empty());
    e.any_hit_count = model::AnyHitCount{1, true};
    EXPECT_TRUE(compare::stated_differences(e, h, false).empty());
    e.any_hit_count = model::AnyHitCount{3, true};
    EXPECT_EQ(compare::stated_differences(e, h, false).size(), 1u);
    e.any_hit_count = model::AnyHitCount{1, false};
    EXPECT_EQ(compare::stated_differences(e, h, false).size(), 1u);
}

TEST(Stated, SkipClosestHitCountsAsAHit) {
    probes::HitRecord h{};
    h.outcome = probes::outcome_unwritten;
    model::Expectation e;
    e.outcome = model::ExpectedOutcome::hit;
    EXPECT_TRUE(compare::stated_differences(e, h, true).empty());
    EXPECT_EQ(compare::stated_differences(e, h, false).size(), 1u);
}

}  // namespace
}  // namespace asb
