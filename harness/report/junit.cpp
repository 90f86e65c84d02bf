// junit.xml: what CI reads.

#include <cstdio>
#include <map>

#include "report/detail.hpp"
#include "report/markup.hpp"
#include "report/report.hpp"

namespace asb::report {

namespace {

using result::CaseResult;
using result::RunResult;
using result::Verdict;

constexpr std::size_t mismatches_in_failure = 10;

// XML 1.0 text or attribute value. Characters XML cannot carry at all (controls other than tab,
// newline, carriage return) are written visibly as "\xNN"; in attributes tab, newline and carriage
// return become character references so that they survive attribute normalisation.
std::string xml_escape(std::string_view text, bool attribute) {
    return detail::escape_markup(text, [attribute](char c, std::string& out) {
        const auto byte = static_cast<unsigned char>(c);
        switch (c) {
            case '"':
                out += attribute ? "&quot;" : "\"";
                break;
            case '\'':
                out += attribute ? "&apos;" : "'";
                break;
            case '\t':
                out += attribute ? "&#9;" : "\t";
                break;
            case '\n':
                out += attribute ? "&#10;" : "\n";
                break;
            case '\r':
                out += "&#13;";
                break;
            default:
                if (byte < 0x20) {
                    char escaped[8];
                    std::snprintf(escaped, sizeof escaped, "\\x%02X", byte);
                    out += escaped;
                } else {
                    out += c;
                }
        }
    });
}

std::string attr(std::string_view name, std::string_view value) {
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on the chained operator+.
    std::string out(" ");
    out.append(name).append("=\"").append(xml_escape(value, true)).append("\"");
    return out;
}

std::string seconds_attr(double seconds) {
    return attr("time", detail::format_double("%.6f", seconds >= 0 ? seconds : 0.0));
}

struct SuiteCounts {
    std::size_t tests = 0, failures = 0, errors = 0, skipped = 0;
    double seconds = 0;
};

result::JunitKind kind_of(Verdict verdict) {
    return result::verdict_info(verdict).junit;
}

void count(SuiteCounts& counts, const CaseResult& case_result) {
    ++counts.tests;
    counts.seconds += case_result.wall_seconds;
    const auto kind = kind_of(case_result.verdict);
    if (kind == result::JunitKind::failure) ++counts.failures;
    if (kind == result::JunitKind::error) ++counts.errors;
    if (kind == result::JunitKind::skipped) ++counts.skipped;
}

// <testsuites> carries no skipped count in the common schemas (Jenkins xunit's junit-10.xsd);
// <testsuite> does.
std::string counts_attrs(const SuiteCounts& counts, bool with_skipped) {
    return attr("tests", std::to_string(counts.tests)) + attr("failures", std::to_string(counts.failures)) +
           attr("errors", std::to_string(counts.errors)) +
           (with_skipped ? attr("skipped", std::to_string(counts.skipped)) : std::string()) +
           seconds_attr(counts.seconds);
}

std::string problem_body(const CaseResult& case_result) {
    std::string body = std::string(result::to_string(case_result.verdict));
    if (!case_result.reason.empty()) body += ": " + case_result.reason;
    body += "\n";
    for (const auto& line : detail::change_lines(case_result, true)) body += "regression: " + line + "\n";
    const auto lines = detail::first_mismatch_lines(case_result, mismatches_in_failure, true);
    for (const auto& line : lines) body += line + "\n";
    for (const auto& message : case_result.validation_messages) body += "validation: " + message + "\n";
    return body;
}

// What CI shows without failing the case: warnings, improvements, an expected failure's reason, and
// the case file (junit-10.xsd allows no file attribute on <testcase>).
std::string system_out(const CaseResult& case_result) {
    std::string text = "file: " + case_result.file + "\n";
    if (case_result.verdict == Verdict::expected_failure) text += "expected failure: " + case_result.reason + "\n";
    const std::string warnings = detail::warnings_text(case_result);
    if (!warnings.empty()) text += "warned: " + warnings + "\n";
    for (const auto& line : detail::change_lines(case_result, false)) text += "improvement: " + line + "\n";
    return text;
}

std::string testcase_xml(const CaseResult& case_result) {
    const std::string tier = case_result.tier.empty() ? std::string("untiered") : case_result.tier;
    std::string out = "    <testcase" + attr("name", case_result.name) + attr("classname", "asbench." + tier) +
                      seconds_attr(case_result.wall_seconds) + ">\n";
    std::string message = case_result.reason.empty() ? std::string(result::to_string(case_result.verdict)) : case_result.reason;
    std::string type(result::to_string(case_result.verdict));
    if (case_result.verdict == Verdict::regressed) {
        type = "regression";
        message = detail::verdict_with_detail(case_result);
    }
    switch (kind_of(case_result.verdict)) {
        case result::JunitKind::failure:
            out += "      <failure" + attr("message", message) + attr("type", type) + ">" +
                   xml_escape(problem_body(case_result), false) + "</failure>\n";
            break;
        case result::JunitKind::error:
            out += "      <error" + attr("message", message) + attr("type", type) + ">" +
                   xml_escape(problem_body(case_result), false) + "</error>\n";
            break;
        case result::JunitKind::skipped:
            out += "      <skipped" + attr("message", message) + "/>\n";
            break;
        case result::JunitKind::pass:
            break;
    }
    out += "      <system-out>" + xml_escape(system_out(case_result), false) + "</system-out>\n";
    return out + "    </testcase>\n";
}

}  // namespace

std::string junit_xml(const RunResult& run) {
    std::vector<std::string> tiers;
    std::map<std::string, SuiteCounts> suite_counts;
    SuiteCounts total;
    for (const auto& case_result : run.cases) {
        const std::string tier = case_result.tier.empty() ? std::string("untiered") : case_result.tier;
        if (!suite_counts.count(tier)) tiers.push_back(tier);
        count(suite_counts[tier], case_result);
        count(total, case_result);
    }
    if (!run.complete) {
        ++total.tests;
        ++total.errors;
    }

    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    out += "<testsuites" + attr("name", "asbench " + run.run_id) + counts_attrs(total, false) + ">\n";
    auto properties = [&run]() {
        std::string text = "    <properties>\n";
        auto property = [&text](std::string_view name, std::string_view value) {
            text += "      <property" + attr("name", name) + attr("value", value) + "/>\n";
        };
        property("run_id", run.run_id);
        property("complete", run.complete ? "true" : "false");
        property("started_utc", run.started_utc);
        property("device", run.device.name);
        property("driver", run.device.driver_name + " " + run.device.driver_version);
        property("baseline_key", run.device.baseline_key);
        property("asbench_version", run.asbench_version);
        text += "    </properties>\n";
        return text;
    };
    for (const auto& tier : tiers) {
        out += "  <testsuite" + attr("name", tier) + counts_attrs(suite_counts[tier], true) +
               attr("timestamp", run.started_utc) + ">\n";
        out += properties();
        for (const auto& case_result : run.cases) {
            const std::string case_tier =
                case_result.tier.empty() ? std::string("untiered") : case_result.tier;
            if (case_tier == tier) out += testcase_xml(case_result);
        }
        out += "  </testsuite>\n";
    }
    if (!run.complete) {
        SuiteCounts run_counts;
        run_counts.tests = 1;
        run_counts.errors = 1;
        out += "  <testsuite" + attr("name", "asbench.run") + counts_attrs(run_counts, true) +
               attr("timestamp", run.started_utc) + ">\n";
        out += properties();
        const std::string message =
            "the run was interrupted: INCOMPLETE, " + std::to_string(run.cases.size()) + " case(s) finished";
        out += "    <testcase" + attr("name", "run_complete") + attr("classname", "asbench.run") +
               seconds_attr(0) + ">\n      <error" + attr("message", message) + attr("type", "incomplete") +
               ">" + xml_escape(message, false) + "</error>\n    </testcase>\n";
        out += "  </testsuite>\n";
    }
    out += "</testsuites>\n";
    return out;
}

}  // namespace asb::report
