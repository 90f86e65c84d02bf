// Custom procedural reports (model::AabbShape::reports): the reference's candidates follow the
// specification's order semantics, and the comparator accepts exactly the reported t, hit kind and
// attributes.
#include <gtest/gtest.h>

#include "compare/compare.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;
using model::AnyHitAction;
using model::ProceduralReport;

// The box [-2, 2]^3 reporting `reports`; one ray from (0, 0, -3) along +z, tmin 0.1, tmax 10.
struct ReportFixture {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
};

ReportFixture report_fixture(std::vector<ProceduralReport> reports, uint32_t ray_flags = 0,
                             model::HitGroup group = model::HitGroup{true, false, AnyHitAction::accept, true},
                             uint32_t geometry_flags = model::geometry_flag::opaque) {
    ReportFixture f;
    scene::Geometry g = aabbs({{-2, -2, -2, 2, 2, 2}}, model::AabbShape::reports, geometry_flags);
    g.aabbs.reports = {std::move(reports)};
    f.scene = make_scene({{g}}, {instance(0)});
    f.scene.sbt.hit_groups = {group};
    f.batch = batch({ray({0, 0, -3}, {0, 0, 1}, 0.1f, 10.0f)}, ray_flags);
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    return f;
}

// The t of each candidate that may be the committed hit of ray 0.
std::vector<double> acceptable_t(const ReportFixture& f) {
    std::vector<double> out;
    for (uint32_t i : reference::acceptable(f.expected, f.expected.rays.at(0)))
        out.push_back(f.expected.candidates[i].t);
    return out;
}

ProceduralReport report(float t, uint32_t kind = 0, std::optional<AnyHitAction> after = std::nullopt) {
    return ProceduralReport{t, kind, after};
}

TEST(Reports, TheCloserLaterReportIsCommitted) {
    auto f = report_fixture({report(0.6f, 0xFE), report(0.5f, 0xFE)});
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.5f});
    EXPECT_FALSE(f.expected.rays[0].miss_allowed);
    auto v = compare::compare_batch(f.expected, f.batch, perfect_records(f.expected, f.batch, false, false));
    EXPECT_EQ(v.failures, 0u);
}

TEST(Reports, TerminateOnFirstHitEndsAtTheFirstAcceptedReport) {
    auto f = report_fixture({report(0.6f, 0xFE), report(0.5f, 0xFE)}, model::ray_flag::terminate_on_first_hit);
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.6f});
    EXPECT_EQ(f.expected.rays[0].candidate_count, 1u);  // 0.5 is never issued
}

TEST(Reports, OutsideTheIntervalIsNoHit) {
    auto f = report_fixture({report(0.05f), report(20.0f)});  // below tmin 0.1, above tmax 10
    EXPECT_TRUE(acceptable_t(f).empty());
    EXPECT_TRUE(f.expected.rays[0].miss_allowed);
}

TEST(Reports, AReportAboveAnAcceptedOneIsNoHit) {
    auto f = report_fixture({report(0.5f, 1), report(0.7f, 2)});
    EXPECT_EQ(f.expected.rays[0].candidate_count, 1u);
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.5f});
}

TEST(Reports, IgnoredReportsDoNotLowerTmax) {
    const model::HitGroup with_any_hit{true, true, AnyHitAction::accept, true};
    auto f = report_fixture({report(0.5f, 1, AnyHitAction::ignore), report(0.7f, 2)}, 0, with_any_hit, 0);
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.7f});
    EXPECT_EQ(f.expected.rays[0].candidate_count, 2u);
}

TEST(Reports, ATerminatingAnyHitEndsTheReports) {
    const model::HitGroup with_any_hit{true, true, AnyHitAction::accept, true};
    auto f = report_fixture({report(0.8f, 1, AnyHitAction::terminate), report(0.5f, 2)}, 0, with_any_hit, 0);
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.8f});
    EXPECT_EQ(f.expected.rays[0].candidate_count, 1u);
}

TEST(Reports, TheGroupActionAppliesWithoutAReportAction) {
    const model::HitGroup ignoring{true, true, AnyHitAction::ignore, true};
    auto f = report_fixture({report(0.5f), report(0.6f, 0, AnyHitAction::accept)}, 0, ignoring, 0);
    EXPECT_EQ(acceptable_t(f), std::vector<double>{0.6f});
    // Opaque geometry runs no any-hit, so neither action applies.
    auto opaque = report_fixture({report(0.5f), report(0.6f, 0, AnyHitAction::ignore)}, 0, ignoring);
    EXPECT_EQ(acceptable_t(opaque), std::vector<double>{0.5f});
}

TEST(Reports, TheComparatorWantsTheExactKindTAndAttributes) {
    auto f = report_fixture({report(0.6f, 0xFE), report(0.5f, 0x7E)});
    const probes::BatchRecords good = perfect_records(f.expected, f.batch, false, false);
    ASSERT_EQ(good.hits[0].hit_kind, 0x7Eu);
    EXPECT_EQ(good.hits[0].barycentrics[0], 1.0f);  // report index 1
    EXPECT_EQ(good.hits[0].barycentrics[1], 8.0f);  // 8 + code 0 (the hit group's action)
    EXPECT_EQ(compare::compare_batch(f.expected, f.batch, good).failures, 0u);
    for (int mutation = 0; mutation < 3; ++mutation) {
        probes::BatchRecords bad = good;
        if (mutation == 0) bad.hits[0].hit_kind = 0x7F;
        if (mutation == 1) bad.hits[0].t = std::nextafter(0.5f, 1.0f);
        if (mutation == 2) bad.hits[0].barycentrics[0] = 0;
        EXPECT_GT(compare::compare_batch(f.expected, f.batch, bad).failures, 0u) << "mutation " << mutation;
    }
}

}  // namespace
}  // namespace asb
