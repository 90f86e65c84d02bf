// The precision class (docs/oracle.md, R2.4): in a series that declares one, the continuous fields
// it names are judged in ulps against its thresholds, a SHOULD (a warning, a failure when strict),
// while which primitive or instance was hit, and whether the ray hit, stay MUST rules.
#include <gtest/gtest.h>

#include <cmath>

#include "compare/compare.hpp"
#include "perfect_records.hpp"
#include "scene_builders.hpp"

namespace asb {
namespace {

using namespace asb::testing;

struct Offset {
    scene::Scene scene;
    scene::RayBatch batch;
    reference::ExpectedBatch expected;
};

// A 4x4 grid at the origin of its BLAS, placed 1000 from the world origin by the instance, and
// rays shot down onto it from 3 above (t = 3 at the grid).
Offset offset_fixture() {
    Offset f;
    f.scene = make_scene({{grid(4, 4, 4.0f)}}, {instance(0, {1, 0, 0, 1000, 0, 1, 0, 1000, 0, 0, 1, 1000})});
    std::vector<scene::Ray> rays;
    for (int i = 0; i < 16; ++i)
        rays.push_back(ray({1000.3f + 0.2f * static_cast<float>(i % 4), 1000.1f + 0.2f * static_cast<float>(i / 4),
                            1003.0f},
                           {0, 0, -1}));
    f.batch = batch(rays);
    reference::ReferenceScene ref(reference::initial_state(f.scene));
    f.expected = ref.trace(f.batch, {});
    return f;
}

uint64_t count_rule(const compare::BatchVerdict& v, const std::string& rule, compare::Severity severity) {
    uint64_t n = 0;
    for (const auto& m : v.first_mismatches) n += m.rule == rule && m.severity == severity;
    return n;
}

TEST(Precision, TOverTheToleranceIsAWarningWithAClassAndAFailureWithout) {
    const Offset f = offset_fixture();
    auto rec = perfect_records(f.expected, f.batch, false, false);
    ASSERT_EQ(compare::compare_batch(f.expected, f.batch, rec).failures, 0u);
    // Every hit t moved by 8000 or 32000 ulps of t = 3: both over T_t here (about 9e-4, 3900 ulps,
    // most of it the fp32 error of the instance's translation by 1000), the first under a
    // 16000-ulp threshold, the second over it.
    const double ulp3 = std::nextafter(3.0f, 4.0f) - 3.0;
    for (uint32_t i = 0; i < 16; ++i) {
        ASSERT_EQ(rec.hits[i].outcome, probes::outcome_closest_hit);
        rec.hits[i].t = static_cast<float>(3.0 + (i % 2 ? 32000 : 8000) * ulp3);
    }
    const compare::CompareOptions all{.max_mismatching_rays = 1000, .strict = std::nullopt};
    const auto must = compare::compare_batch(f.expected, f.batch, rec, all);
    EXPECT_EQ(must.failures_by_rule.at("R1.2 hit t"), 16u) << "T_t is below 8000 ulps";

    model::PrecisionThresholds thresholds;
    thresholds.t = 16000;
    compare::CompareOptions with_class = all;
    with_class.precision = &thresholds;
    const auto warned = compare::compare_batch(f.expected, f.batch, rec, with_class);
    EXPECT_EQ(warned.failures, 0u);
    EXPECT_EQ(warned.warnings_by_rule.at(compare::rule_precision), 8u);
    EXPECT_EQ(count_rule(warned, compare::rule_precision, compare::Severity::warning), 8u);
    EXPECT_NEAR(warned.precision_max_ulps.at("t"), 32000, 8);

    with_class.strict = true;
    const auto strict = compare::compare_batch(f.expected, f.batch, rec, with_class);
    EXPECT_EQ(strict.failures_by_rule.at(compare::rule_precision), 8u);
    EXPECT_EQ(strict.warnings, 0u);

    // A class for other fields leaves t a MUST.
    model::PrecisionThresholds other;
    other.barycentrics = 1e6;
    compare::CompareOptions bary_only = all;
    bary_only.precision = &other;
    EXPECT_EQ(compare::compare_batch(f.expected, f.batch, rec, bary_only).failures_by_rule.at("R1.2 hit t"), 16u);
}

TEST(Precision, AWrongPrimitiveOrAMissStaysAMustFailure) {
    const Offset f = offset_fixture();
    auto rec = perfect_records(f.expected, f.batch, false, false);
    model::PrecisionThresholds thresholds;
    thresholds.t = 1e9;
    thresholds.barycentrics = 1e9;
    compare::CompareOptions options{.max_mismatching_rays = 1000, .strict = std::nullopt};
    options.precision = &thresholds;
    rec.hits[0].primitive_id = (rec.hits[0].primitive_id + 5) % 32;  // another cell of the grid
    rec.hits[1].outcome = probes::outcome_miss;
    rec.hits[1].closest_hit_invocations = 0;
    rec.hits[1].miss_invocations = 1;
    const auto v = compare::compare_batch(f.expected, f.batch, rec, options);
    EXPECT_EQ(v.failures_by_rule.at("R5.5 closest hit"), 1u);
    EXPECT_EQ(v.failures_by_rule.at("R5.5 miss"), 1u);
    EXPECT_EQ(v.warnings, 0u);
}

TEST(Precision, BarycentricsAreUlpsOfOneAndTheirRangeJoinsTheClass) {
    const Offset f = offset_fixture();
    auto rec = perfect_records(f.expected, f.batch, false, false);
    model::PrecisionThresholds thresholds;
    thresholds.barycentrics = 64;
    compare::CompareOptions options{.max_mismatching_rays = 1000, .strict = std::nullopt};
    options.precision = &thresholds;
    rec.hits[2].barycentrics[0] += static_cast<float>(32 * 0x1.0p-23);   // under 64 ulps of 1
    rec.hits[3].barycentrics[0] += static_cast<float>(128 * 0x1.0p-23);  // over
    const auto v = compare::compare_batch(f.expected, f.batch, rec, options);
    EXPECT_EQ(v.failures, 0u);
    EXPECT_EQ(count_rule(v, compare::rule_precision, compare::Severity::warning), 1u);
    ASSERT_FALSE(v.first_mismatches.empty());
    EXPECT_EQ(v.first_mismatches.front().ray, 3u);
    EXPECT_EQ(v.first_mismatches.front().field, "barycentrics");
}

}  // namespace
}  // namespace asb
