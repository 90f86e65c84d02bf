#include "sample_run.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <limits>

namespace asb::report::testing {

using result::CaseResult;
using result::RunResult;
using result::Verdict;

namespace {

compare::Mismatch make_mismatch(uint32_t ray, const std::string& field, compare::Severity severity) {
    compare::Mismatch mismatch;
    mismatch.ray = ray;
    mismatch.stage = "closest_hit";
    mismatch.field = field;
    mismatch.rule = "R5.5 closest hit";
    mismatch.expected = "t in [1.0, 1.0000002] <within 4 ulps> & \"near\"";
    mismatch.observed = "t = 1.5";
    mismatch.severity = severity;
    mismatch.reproduce =
        "origin (0, 0, -1) direction (0, 0, 1) tmin 0 tmax 1e30 flags 0x1 mask 0xff batch b0";
    return mismatch;
}

measure::TimingStats make_timing(double median, double relative_error, double time_spent,
                                 bool target_reached) {
    measure::TimingStats stats;
    stats.samples = {median * 0.99, median, median * 1.01, 0.1, 1.0 / 3.0};
    stats.outliers = {3, 4};
    stats.method.kind = "steady";
    stats.method.repetitions_per_submission = 5;
    stats.method.submissions = 1;
    stats.method.warmup_submissions = 2;
    stats.method.warmup_repetitions = 6;
    stats.method.warmup_seconds = median * 6;
    stats.method.settled = true;
    stats.median = median;
    stats.mad = median * 0.01;
    stats.ci_low = median * 0.995;
    stats.ci_high = median * 1.005;
    stats.relative_error = relative_error;
    stats.time_spent = time_spent;
    stats.target_reached = target_reached;
    stats.cpu_wall_median = median * 1.2;
    return stats;
}

}  // namespace

CaseResult make_case(const std::string& name, const std::string& tier, Verdict verdict,
                     const std::string& reason) {
    CaseResult case_result;
    case_result.name = name;
    case_result.file = "cases/" + tier + "/" + name + ".json";
    case_result.tier = tier;
    case_result.verdict = verdict;
    case_result.reason = reason;
    case_result.wall_seconds = 1.0;
    return case_result;
}

RunResult make_full_run() {
    RunResult run;
    run.schema_version = result::results_schema_version;
    run.run_id = "20240501-120000-llvmpipe";
    run.started_utc = "2024-05-01T12:00:00Z";
    run.duration_seconds = 42.125;
    run.complete = false;
    run.command_line = "asbench run --tier smoke --repeat 'a|b'";
    run.asbench_version = "0.1.0-test";
    run.asbench_commit = "0123456789ab-dirty";
    run.shard = result::ShardManifest{1, 3, 47, "00112233445566778899aabbccddeeff"};
    run.device.name = "llvmpipe (LLVM 15.0.6, 256 bits)";
    run.device.driver_name = "llvmpipe";
    run.device.driver_info = "Mesa 25.0.1 \xE2\x80\x94 info";  // an em dash: UTF-8 survives
    run.device.driver_version = "25.0.1";
    run.device.vendor_id = 0x10005;
    run.device.device_id = 0xFFFFFFFFu;
    run.device.api_version = "1.3.289";
    run.device.driver_uuid = "00112233445566778899aabbccddeeff";
    run.device.baseline_key = "llvmpipe-25.0.1";

    CaseResult triangles =
        make_case("basic_triangles", "smoke", Verdict::failed, "2 rays <hit> the wrong & \"primitive\"");
    triangles.tags = {"triangles", "closest-hit"};
    compare::BatchVerdict batch;
    batch.batch = "b0";
    batch.rays = 1024;
    batch.rays_checked = 1000;
    batch.rays_ambiguous = 7;
    batch.rays_skipped_undefined = 3;
    batch.failures = 2;
    batch.warnings = 1;
    batch.watertight_violations = 4;
    batch.hits_expected = 900;
    batch.hits_observed = 898;
    batch.failures_by_rule = {{"R5.5 closest hit", 2}, {"R2.1 watertightness", 4}};
    batch.warnings_by_rule = {{"R5.5 closest hit", 1}};
    compare::ErrorStats t_error;
    t_error.count = 898;
    t_error.max_abs = 1e-7;
    t_error.max_rel = 2.5e-8;
    t_error.max_ulps = 3;
    t_error.p50_ulps = 0.5;
    t_error.p90_ulps = 1;
    t_error.p99_ulps = 2;
    batch.errors["t"] = t_error;
    batch.first_mismatches = {make_mismatch(12, "primitive_id", compare::Severity::failure),
                              make_mismatch(40, "t", compare::Severity::warning)};
    triangles.batches = {batch};

    result::BuildRecord blas;
    blas.structure = "mesh";
    blas.operation = "build";
    blas.build_flags = 0x2 | 0x4;
    blas.geometry_count = 2;
    blas.primitive_count = 5'000'000'000ull;  // beyond 32 bits
    blas.acceleration_structure_size = 3 * 1024 * 1024;
    blas.build_scratch_size = 512 * 1024;
    blas.update_scratch_size = 64 * 1024;
    blas.compacted_size = 2 * 1024 * 1024;
    blas.serialized_size = 3 * 1024 * 1024 + 128;
    blas.device_seconds = 0.004;
    result::BuildRecord tlas;
    tlas.structure = "tlas";
    tlas.operation = "build";
    tlas.build_flags = 1;
    tlas.geometry_count = 1;
    tlas.primitive_count = 16;
    tlas.acceleration_structure_size = 4096;
    tlas.build_scratch_size = 2048;
    tlas.update_scratch_size = 1024;
    tlas.device_seconds = 1e-5;  // compacted_size and serialized_size left empty on purpose
    triangles.builds = {blas, tlas};

    triangles.timings["blas_build:mesh"] = make_timing(0.004, 0.01, 0.5, true);
    triangles.timings["trace:b0"] = make_timing(0.002, 0.2, 0.25, false);
    triangles.metrics = {{"blas_build_triangles_per_second:mesh", 2.5e6},
                         {"trace_rays_per_second:b0", 512000.0},
                         {"compaction_ratio:mesh", 2.0 / 3.0},
                         {"update_over_rebuild:mesh", 0.35},
                         {"bytes_per_primitive:mesh", 62.9145728},
                         {"stress:offset:0.001", 1.0},
                         {"stress:offset:0.1", 4.0},
                         {"stress:offset:0.01", 2.0},
                         {"denormal", std::numeric_limits<double>::denorm_min()},
                         {"largest", std::numeric_limits<double>::max()},
                         {"negative_zero", -0.0},
                         {"not_a_number", std::numeric_limits<double>::quiet_NaN()},
                         {"infinite", std::numeric_limits<double>::infinity()},
                         {"minus_infinite", -std::numeric_limits<double>::infinity()},
                         {"tenth", 0.1}};
    triangles.facts = {{"compaction", "compacted size smaller than original"},
                       {"covers:closest_hit", "R5.5"},
                       {"covers:watertight", "R2.1"}};
    triangles.ledger.structures_built = 2;
    triangles.ledger.structures_reused = 1;
    triangles.ledger.shaders_compiled = 5;
    triangles.ledger.pipelines_created = 1;
    triangles.ledger.pipelines_reused = 2;
    triangles.ledger.pipeline_seconds = 0.0125;
    triangles.ledger.reference_seconds = 0.5;
    triangles.ledger.pipeline_cache_hits = 3;
    triangles.ledger.bytes_allocated = 123456789;
    triangles.ledger.queries_issued = 4;
    triangles.ledger.queries_by_type = {{"compacted_size", 1}, {"timestamp", 3}};
    triangles.ledger.reference_cache_hits = 6;
    triangles.ledger.reference_computed = 7;
    triangles.ledger.skipped = {"serialization: not asked for"};
    triangles.wall_seconds = 3.5;
    triangles.device_seconds = 0.75;
    triangles.harness_overhead_seconds = 2.75;
    triangles.validation_messages = {"VUID-vkCmdTraceRaysKHR-None-02699: <descriptor>"};

    CaseResult skipped =
        make_case("needs_motion_blur", "full", Verdict::skipped, "VK_NV_ray_tracing_motion_blur absent");
    skipped.tags = {"motion"};
    skipped.facts = {{"covers:closest_hit", "R5.5"}};
    CaseResult passed = make_case("aabb_spheres", "smoke", Verdict::passed);
    passed.facts = {{"covers:intersection", "R6.1"}};

    run.cases = {passed, triangles, skipped};
    return run;
}

namespace {

void expect_same_double(double expected, double actual, const std::string& where) {
    EXPECT_EQ(std::bit_cast<uint64_t>(expected), std::bit_cast<uint64_t>(actual))
        << where << ": expected " << expected << ", got " << actual;
}

void expect_same_doubles(const std::vector<double>& expected, const std::vector<double>& actual,
                         const std::string& where) {
    ASSERT_EQ(expected.size(), actual.size()) << where;
    for (std::size_t i = 0; i < expected.size(); ++i) {
        expect_same_double(expected[i], actual[i], where + "[" + std::to_string(i) + "]");
    }
}

void expect_same_timing(const measure::TimingStats& expected, const measure::TimingStats& actual,
                        const std::string& where) {
    expect_same_doubles(expected.samples, actual.samples, where + ".samples");
    EXPECT_EQ(expected.outliers, actual.outliers) << where;
    EXPECT_EQ(expected.method, actual.method) << where;
    expect_same_double(expected.median, actual.median, where + ".median");
    expect_same_double(expected.mad, actual.mad, where + ".mad");
    expect_same_double(expected.ci_low, actual.ci_low, where + ".ci_low");
    expect_same_double(expected.ci_high, actual.ci_high, where + ".ci_high");
    expect_same_double(expected.relative_error, actual.relative_error, where + ".relative_error");
    expect_same_double(expected.time_spent, actual.time_spent, where + ".time_spent");
    EXPECT_EQ(expected.target_reached, actual.target_reached) << where;
    expect_same_double(expected.cpu_wall_median, actual.cpu_wall_median, where + ".cpu_wall_median");
}

void expect_same_batch(const compare::BatchVerdict& expected, const compare::BatchVerdict& actual,
                       const std::string& where) {
    EXPECT_EQ(expected.batch, actual.batch) << where;
    EXPECT_EQ(expected.rays, actual.rays) << where;
    EXPECT_EQ(expected.rays_checked, actual.rays_checked) << where;
    EXPECT_EQ(expected.rays_ambiguous, actual.rays_ambiguous) << where;
    EXPECT_EQ(expected.rays_skipped_undefined, actual.rays_skipped_undefined) << where;
    EXPECT_EQ(expected.failures, actual.failures) << where;
    EXPECT_EQ(expected.warnings, actual.warnings) << where;
    EXPECT_EQ(expected.watertight_violations, actual.watertight_violations) << where;
    EXPECT_EQ(expected.hits_expected, actual.hits_expected) << where;
    EXPECT_EQ(expected.hits_observed, actual.hits_observed) << where;
    EXPECT_EQ(expected.failures_by_rule, actual.failures_by_rule) << where;
    ASSERT_EQ(expected.errors.size(), actual.errors.size()) << where;
    for (const auto& [field, stats] : expected.errors) {
        ASSERT_TRUE(actual.errors.count(field)) << where << " errors." << field;
        const auto& other = actual.errors.at(field);
        const std::string here = where + ".errors." + field;
        EXPECT_EQ(stats.count, other.count) << here;
        expect_same_double(stats.max_abs, other.max_abs, here + ".max_abs");
        expect_same_double(stats.max_rel, other.max_rel, here + ".max_rel");
        expect_same_double(stats.max_ulps, other.max_ulps, here + ".max_ulps");
        expect_same_double(stats.p50_ulps, other.p50_ulps, here + ".p50_ulps");
        expect_same_double(stats.p90_ulps, other.p90_ulps, here + ".p90_ulps");
        expect_same_double(stats.p99_ulps, other.p99_ulps, here + ".p99_ulps");
    }
    ASSERT_EQ(expected.first_mismatches.size(), actual.first_mismatches.size()) << where;
    for (std::size_t i = 0; i < expected.first_mismatches.size(); ++i) {
        const auto& a = expected.first_mismatches[i];
        const auto& b = actual.first_mismatches[i];
        EXPECT_EQ(a.ray, b.ray) << where;
        EXPECT_EQ(a.stage, b.stage) << where;
        EXPECT_EQ(a.field, b.field) << where;
        EXPECT_EQ(a.rule, b.rule) << where;
        EXPECT_EQ(a.expected, b.expected) << where;
        EXPECT_EQ(a.observed, b.observed) << where;
        EXPECT_EQ(a.severity, b.severity) << where;
        EXPECT_EQ(a.reproduce, b.reproduce) << where;
    }
}

void expect_same_build(const result::BuildRecord& expected, const result::BuildRecord& actual,
                       const std::string& where) {
    EXPECT_EQ(expected.structure, actual.structure) << where;
    EXPECT_EQ(expected.operation, actual.operation) << where;
    EXPECT_EQ(expected.build_flags, actual.build_flags) << where;
    EXPECT_EQ(expected.geometry_count, actual.geometry_count) << where;
    EXPECT_EQ(expected.primitive_count, actual.primitive_count) << where;
    EXPECT_EQ(expected.acceleration_structure_size, actual.acceleration_structure_size) << where;
    EXPECT_EQ(expected.build_scratch_size, actual.build_scratch_size) << where;
    EXPECT_EQ(expected.update_scratch_size, actual.update_scratch_size) << where;
    EXPECT_EQ(expected.compacted_size, actual.compacted_size) << where;
    EXPECT_EQ(expected.serialized_size, actual.serialized_size) << where;
    ASSERT_EQ(expected.device_seconds.has_value(), actual.device_seconds.has_value()) << where;
    if (expected.device_seconds) expect_same_double(*expected.device_seconds, *actual.device_seconds, where);
}

void expect_same_case(const CaseResult& expected, const CaseResult& actual) {
    const std::string where = "case " + expected.name;
    EXPECT_EQ(expected.name, actual.name);
    EXPECT_EQ(expected.file, actual.file) << where;
    EXPECT_EQ(expected.tier, actual.tier) << where;
    EXPECT_EQ(expected.tags, actual.tags) << where;
    EXPECT_EQ(expected.verdict, actual.verdict) << where;
    EXPECT_EQ(expected.reason, actual.reason) << where;
    ASSERT_EQ(expected.batches.size(), actual.batches.size()) << where;
    for (std::size_t i = 0; i < expected.batches.size(); ++i) {
        expect_same_batch(expected.batches[i], actual.batches[i], where + " batch " + std::to_string(i));
    }
    ASSERT_EQ(expected.builds.size(), actual.builds.size()) << where;
    for (std::size_t i = 0; i < expected.builds.size(); ++i) {
        expect_same_build(expected.builds[i], actual.builds[i], where + " build " + std::to_string(i));
    }
    ASSERT_EQ(expected.timings.size(), actual.timings.size()) << where;
    for (const auto& [key, stats] : expected.timings) {
        ASSERT_TRUE(actual.timings.count(key)) << where << " timing " << key;
        expect_same_timing(stats, actual.timings.at(key), where + " timing " + key);
    }
    ASSERT_EQ(expected.metrics.size(), actual.metrics.size()) << where;
    for (const auto& [key, value] : expected.metrics) {
        ASSERT_TRUE(actual.metrics.count(key)) << where << " metric " << key;
        expect_same_double(value, actual.metrics.at(key), where + " metric " + key);
    }
    EXPECT_EQ(expected.facts, actual.facts) << where;
    const auto& a = expected.ledger;
    const auto& b = actual.ledger;
    EXPECT_EQ(a.structures_built, b.structures_built) << where;
    EXPECT_EQ(a.structures_reused, b.structures_reused) << where;
    EXPECT_EQ(a.shaders_compiled, b.shaders_compiled) << where;
    EXPECT_EQ(a.pipelines_created, b.pipelines_created) << where;
    EXPECT_EQ(a.pipelines_reused, b.pipelines_reused) << where;
    EXPECT_EQ(a.pipeline_seconds, b.pipeline_seconds) << where;
    EXPECT_EQ(a.reference_seconds, b.reference_seconds) << where;
    EXPECT_EQ(a.pipeline_cache_hits, b.pipeline_cache_hits) << where;
    EXPECT_EQ(a.bytes_allocated, b.bytes_allocated) << where;
    EXPECT_EQ(a.queries_issued, b.queries_issued) << where;
    EXPECT_EQ(a.queries_by_type, b.queries_by_type) << where;
    EXPECT_EQ(a.reference_cache_hits, b.reference_cache_hits) << where;
    EXPECT_EQ(a.reference_computed, b.reference_computed) << where;
    EXPECT_EQ(a.skipped, b.skipped) << where;
    expect_same_double(expected.wall_seconds, actual.wall_seconds, where + " wall_seconds");
    expect_same_double(expected.device_seconds, actual.device_seconds, where + " device_seconds");
    expect_same_double(expected.harness_overhead_seconds, actual.harness_overhead_seconds,
                       where + " harness_overhead_seconds");
    EXPECT_EQ(expected.validation_messages, actual.validation_messages) << where;
}

}  // namespace

void expect_same_run(const RunResult& expected, const RunResult& actual) {
    EXPECT_EQ(expected.schema_version, actual.schema_version);
    EXPECT_EQ(expected.run_id, actual.run_id);
    EXPECT_EQ(expected.started_utc, actual.started_utc);
    expect_same_double(expected.duration_seconds, actual.duration_seconds, "duration_seconds");
    EXPECT_EQ(expected.complete, actual.complete);
    EXPECT_EQ(expected.command_line, actual.command_line);
    EXPECT_EQ(expected.asbench_version, actual.asbench_version);
    EXPECT_EQ(expected.device.name, actual.device.name);
    EXPECT_EQ(expected.device.driver_name, actual.device.driver_name);
    EXPECT_EQ(expected.device.driver_info, actual.device.driver_info);
    EXPECT_EQ(expected.device.driver_version, actual.device.driver_version);
    EXPECT_EQ(expected.device.vendor_id, actual.device.vendor_id);
    EXPECT_EQ(expected.device.device_id, actual.device.device_id);
    EXPECT_EQ(expected.device.api_version, actual.device.api_version);
    EXPECT_EQ(expected.device.driver_uuid, actual.device.driver_uuid);
    EXPECT_EQ(expected.device.baseline_key, actual.device.baseline_key);
    EXPECT_EQ(expected.asbench_commit, actual.asbench_commit);
    EXPECT_EQ(expected.shard, actual.shard);
    EXPECT_EQ(expected.baseline, actual.baseline);
    EXPECT_EQ(expected.ab, actual.ab);
    ASSERT_EQ(expected.cases.size(), actual.cases.size());
    for (std::size_t i = 0; i < expected.cases.size(); ++i)
        expect_same_case(expected.cases[i], actual.cases[i]);
}

}  // namespace asb::report::testing
