#include "report/detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace asb::report::detail {

using result::Verdict;

std::string_view severity_name(compare::Severity severity) {
    switch (severity) {
        case compare::Severity::pass:
            return "pass";
        case compare::Severity::warning:
            return "warning";
        case compare::Severity::failure:
            return "failure";
    }
    return "unknown";
}

std::optional<compare::Severity> severity_from_name(std::string_view name) {
    for (auto severity : {compare::Severity::pass, compare::Severity::warning, compare::Severity::failure}) {
        if (severity_name(severity) == name) return severity;
    }
    return std::nullopt;
}

bool verdict_is_bad(Verdict verdict) {
    const auto junit = result::verdict_info(verdict).junit;
    return junit == result::JunitKind::failure || junit == result::JunitKind::error;
}

std::string warnings_text(const result::CaseResult& case_result) {
    const auto by_rule = result::warnings_by_rule(case_result);
    uint64_t total = 0;
    std::string rules;
    for (const auto& [rule, count] : by_rule) {
        total += count;
        rules += (rules.empty() ? "" : ", ") + rule + " " + std::to_string(count);
    }
    if (total == 0) return {};
    if (by_rule.size() == 1) rules = by_rule.begin()->first;  // the count is the total
    return std::to_string(total) + " warning" + (total == 1 ? "" : "s") + ": " + rules;
}

std::vector<std::string> change_lines(const result::CaseResult& case_result, bool regressions) {
    std::vector<std::string> lines;
    for (const auto& change : case_result.changes) {
        if (change.regression != regressions) continue;
        std::string line = change.metric + " " + format_double("%+.1f%%", change.relative_change * 100);
        if (change.model == "exact") {
            line += " (" + format_double("%.17g", change.baseline) + " -> " + format_double("%.17g", change.current) +
                    ", exact)";
        } else {
            line += " (" + format_double("%.3g%%", 100 * change.confidence) + " interval " +
                    format_double("%+.1f%%", change.ci_low * 100) + " to " + format_double("%+.1f%%", change.ci_high * 100);
            if (change.p_value < 1) line += ", p = " + format_double("%.2g", change.p_value);
            line += ", threshold " + format_double("%.3g%%", change.threshold * 100) + ", " + change.model + ")";
        }
        if (!change.against.empty()) line += " against " + change.against;
        lines.push_back(line);
    }
    return lines;
}

std::string verdict_with_detail(const result::CaseResult& case_result) {
    std::string text(result::to_string(case_result.verdict));
    if (case_result.verdict == Verdict::regressed) {
        std::string metrics;
        for (const auto& change : case_result.changes)
            if (change.regression)
                metrics += (metrics.empty() ? "" : ", ") + change.metric + " " +
                           format_double("%+.1f%%", change.relative_change * 100);
        return text + " (" + metrics + ")";
    }
    const std::string warnings = warnings_text(case_result);
    if (!warnings.empty() && (case_result.verdict == Verdict::warned || case_result.verdict == Verdict::passed))
        return text + " (" + warnings + ")";
    return text;
}

std::string verdict_counts(const std::vector<result::CaseResult>& cases) {
    std::string out;
    for (Verdict verdict : result::verdicts_worst_first()) {
        const auto n = std::count_if(cases.begin(), cases.end(), [&](const auto& c) { return c.verdict == verdict; });
        if (n > 0) out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + std::string(result::to_string(verdict));
    }
    return out;
}

namespace {

void widen(std::optional<ValueRange>& range, double value) {
    if (!range) {
        range = ValueRange{value, value, 1};
        return;
    }
    range->min = std::min(range->min, value);
    range->max = std::max(range->max, value);
    ++range->count;
}

std::optional<ValueRange> metric_range(const result::CaseResult& case_result, std::string_view prefix) {
    std::optional<ValueRange> range;
    for (const auto& [key, value] : case_result.metrics) {
        if (key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0) widen(range, value);
    }
    return range;
}

bool is_structure_build(const std::string& operation) {
    return operation == "build" || operation == "batched_build";
}

}  // namespace

std::optional<ValueRange> bytes_per_primitive(const result::CaseResult& case_result) {
    return metric_range(case_result, "bytes_per_primitive:");
}

KeyMetrics key_metrics(const result::CaseResult& case_result) {
    KeyMetrics metrics;
    metrics.build_rate = metric_range(case_result, "blas_build_triangles_per_second:");
    metrics.trace_rate = metric_range(case_result, "trace_rays_per_second:");
    metrics.compaction_ratio = metric_range(case_result, "compaction_ratio:");
    for (const auto& build : case_result.builds) {
        if (is_structure_build(build.operation)) {
            metrics.structure_bytes = metrics.structure_bytes.value_or(0) + build.acceleration_structure_size;
        }
    }
    if (!metrics.compaction_ratio) {
        for (const auto& build : case_result.builds) {
            if (build.compacted_size && build.acceleration_structure_size > 0) {
                widen(metrics.compaction_ratio, static_cast<double>(*build.compacted_size) /
                                                    static_cast<double>(build.acceleration_structure_size));
            }
        }
    }
    for (const auto& [key, stats] : case_result.timings) {
        // One sample (the single trace of a case that times nothing) has no interval to report.
        if (stats.samples.size() == 1) continue;
        metrics.timing_error =
            std::max(metrics.timing_error.value_or(stats.relative_error), stats.relative_error);
        metrics.timing_targets_reached = metrics.timing_targets_reached && stats.target_reached;
    }
    for (const auto& batch : case_result.batches) {
        metrics.mismatches += batch.failures;
        metrics.watertight_violations += batch.watertight_violations;
    }
    return metrics;
}

std::string format_double(const char* printf_format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, printf_format, value);
    return buffer;
}

std::string format_si(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    const double magnitude = std::fabs(value);
    struct Prefix {
        double scale;
        const char* suffix;
    };
    static constexpr Prefix prefixes[] = {{1e12, " T"}, {1e9, " G"}, {1e6, " M"}, {1e3, " k"}};
    for (const auto& prefix : prefixes) {
        if (magnitude >= prefix.scale) return format_double("%.3g", value / prefix.scale) + prefix.suffix;
    }
    return format_double("%.3g", value);
}

std::string format_range(const ValueRange& range, std::string (*format)(double)) {
    if (range.count <= 1 || range.min == range.max) return format(range.min);
    return format(range.min) + ".." + format(range.max);
}

std::string format_ratio(double value) {
    return format_double("%.3f", value);
}

std::string format_percent(double fraction) {
    return format_double("%.3g", fraction * 100.0) + "%";
}

std::string format_seconds(double seconds) {
    return format_double("%.3g", seconds) + " s";
}

std::string sanitize_utf8(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    static constexpr std::string_view replacement = "\xEF\xBF\xBD";
    std::size_t i = 0;
    while (i < text.size()) {
        const auto lead = static_cast<unsigned char>(text[i]);
        if (lead < 0x80) {
            out += static_cast<char>(lead);
            ++i;
            continue;
        }
        std::size_t length = 0;
        uint32_t code_point = 0;
        uint32_t minimum = 0;
        if ((lead & 0xE0) == 0xC0) {
            length = 2, code_point = lead & 0x1F, minimum = 0x80;
        } else if ((lead & 0xF0) == 0xE0) {
            length = 3, code_point = lead & 0x0F, minimum = 0x800;
        } else if ((lead & 0xF8) == 0xF0) {
            length = 4, code_point = lead & 0x07, minimum = 0x10000;
        }
        bool valid = length > 0 && i + length <= text.size();
        for (std::size_t k = 1; valid && k < length; ++k) {
            const auto continuation = static_cast<unsigned char>(text[i + k]);
            if ((continuation & 0xC0) != 0x80) {
                valid = false;
            } else {
                code_point = (code_point << 6) | (continuation & 0x3F);
            }
        }
        valid = valid && code_point >= minimum && code_point <= 0x10FFFF &&
                !(code_point >= 0xD800 && code_point <= 0xDFFF) && code_point != 0xFFFE &&
                code_point != 0xFFFF;
        if (valid) {
            out.append(text.substr(i, length));
            i += length;
        } else {
            out.append(replacement);
            ++i;
        }
    }
    return out;
}

std::string describe_mismatch(std::string_view batch, const compare::Mismatch& mismatch,
                              bool with_reproduce) {
    std::string line = "batch " + std::string(batch) + " ray " + std::to_string(mismatch.ray) + " " +
                       mismatch.stage + "." + mismatch.field + " [" + mismatch.rule + "]";
    if (mismatch.severity != compare::Severity::failure)
        line += " (" + std::string(severity_name(mismatch.severity)) + ")";
    line += ": expected " + mismatch.expected + ", observed " + mismatch.observed;
    if (with_reproduce && !mismatch.reproduce.empty()) line += "; reproduce: " + mismatch.reproduce;
    return line;
}

std::vector<std::string> first_mismatch_lines(const result::CaseResult& case_result, std::size_t limit,
                                              bool with_reproduce) {
    std::vector<std::string> lines;
    for (const auto& batch : case_result.batches) {
        for (const auto& mismatch : batch.first_mismatches) {
            if (lines.size() >= limit) return lines;
            lines.push_back(describe_mismatch(batch.batch, mismatch, with_reproduce));
        }
    }
    return lines;
}

}  // namespace asb::report::detail
