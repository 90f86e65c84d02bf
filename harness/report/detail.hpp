// Private to the report stage: verdict names, key metrics of a case, text formatting and escaping
// shared by the summary, JUnit, HTML and progress writers. Not included outside harness/report.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "result/run_result.hpp"

namespace asb::report::detail {

std::string_view severity_name(compare::Severity severity);
std::optional<compare::Severity> severity_from_name(std::string_view name);

// Verdicts that make a run red (JUnit <failure> or <error>).
bool verdict_is_bad(result::Verdict verdict);

// "1126 warnings: R2.1 watertightness"; with several rules "12 warnings: R2.1 ... 10, R2.4 ... 2";
// empty without warnings.
std::string warnings_text(const result::CaseResult& case_result);
// One line per regression or improvement: "trace:ortho_1m +35.2% (99% interval +20.1% to
// +51.0%, p = 0.0012, threshold 5%) against baseline lavapipe-25.0.7 (3 runs)".
std::vector<std::string> change_lines(const result::CaseResult& case_result, bool regressions);
// The verdict with what a reader needs beside it: "warned (1126 warnings: R2.1 ...)",
// "regressed (trace:ortho_1m +35.2%)", or the bare name.
std::string verdict_with_detail(const result::CaseResult& case_result);
// Verdict counts over the cases, worst first: "2 failed, 1 regressed, 44 passed".
std::string verdict_counts(const std::vector<result::CaseResult>& cases);

// Smallest and largest of several values of one kind of metric.
struct ValueRange {
    double min = 0, max = 0;
    std::size_t count = 0;
};

// What a one-line summary of a case shows.
struct KeyMetrics {
    std::optional<ValueRange>
        build_rate;  // triangles per second, metrics "blas_build_triangles_per_second:*"
    std::optional<ValueRange> trace_rate;     // rays per second, metrics "trace_rays_per_second:*"
    std::optional<uint64_t> structure_bytes;  // sum of acceleration_structure_size over build records
    // metrics "compaction_ratio:*"; without them compacted_size / acceleration_structure_size of builds
    std::optional<ValueRange> compaction_ratio;
    std::optional<double> timing_error;  // largest relative_error over the case's timings
    bool timing_targets_reached = true;  // every timing reached its target
    uint64_t mismatches = 0;             // failures over all batches
    uint64_t watertight_violations = 0;
};

KeyMetrics key_metrics(const result::CaseResult& case_result);
// Bytes of acceleration structure per primitive (metrics "bytes_per_primitive:*").
std::optional<ValueRange> bytes_per_primitive(const result::CaseResult& case_result);

// "1.23 M", "456 k", "12.3"; "nan", "inf" for non-finite values.
std::string format_si(double value);
// A range as "a" or "a..b" with the given formatter.
std::string format_range(const ValueRange& range, std::string (*format)(double));
std::string format_ratio(double value);       // "0.625"
std::string format_percent(double fraction);  // "1.25%"
std::string format_seconds(double seconds);   // "0.0123 s"
std::string format_double(const char* printf_format, double value);

// Text with invalid UTF-8 sequences (and noncharacters U+FFFE/U+FFFF, surrogates) replaced by U+FFFD.
std::string sanitize_utf8(std::string_view text);

// A one-line description of a mismatch: "batch b ray 12 closest_hit.t [R5.5 ...]: expected ..., observed
// ...". With `with_reproduce`, the reproduce text follows.
std::string describe_mismatch(std::string_view batch, const compare::Mismatch& mismatch, bool with_reproduce);

// Up to `limit` first mismatches over all batches of a case.
std::vector<std::string> first_mismatch_lines(const result::CaseResult& case_result, std::size_t limit,
                                              bool with_reproduce);

}  // namespace asb::report::detail
