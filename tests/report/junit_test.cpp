#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <vector>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using result::Verdict;
using testing::make_case;
using testing::make_full_run;

// A tiny XML reader, enough to check well-formedness of what junit_xml writes: balanced tags,
// quoted attributes, only the five predefined entities and numeric references, no raw '<' or
// '&' in text, no characters XML 1.0 forbids.
struct Element {
    std::string name;
    std::map<std::string, std::string> attributes;
    std::string text;  // unescaped character data directly inside
    std::vector<Element> children;

    std::vector<const Element*> all(const std::string& wanted) const {
        std::vector<const Element*> found;
        for (const auto& child : children) {
            if (child.name == wanted) found.push_back(&child);
            for (const auto* deeper : child.all(wanted)) found.push_back(deeper);
        }
        return found;
    }
};

class XmlReader {
  public:
    explicit XmlReader(const std::string& text) : text_(text) {}

    Element document() {
        if (text_.rfind("<?xml", 0) == 0) position_ = text_.find("?>") + 2;
        skip_space();
        Element root = element();
        skip_space();
        if (position_ != text_.size()) fail("content after the root element");
        return root;
    }

  private:
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(what + " at byte " + std::to_string(position_));
    }
    void skip_space() {
        while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_])))
            ++position_;
    }
    std::string name() {
        const auto start = position_;
        while (position_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[position_])) || text_[position_] == '-' ||
                text_[position_] == '_' || text_[position_] == '.' || text_[position_] == ':')) {
            ++position_;
        }
        if (start == position_) fail("expected a name");
        return text_.substr(start, position_ - start);
    }
    void check_char(char c) const {
        const auto byte = static_cast<unsigned char>(c);
        if (byte < 0x20 && c != '\t' && c != '\n' && c != '\r') fail("control character in XML");
    }
    std::string unescape(const std::string& raw) const {
        std::string out;
        for (std::size_t i = 0; i < raw.size(); ++i) {
            check_char(raw[i]);
            if (raw[i] == '<') fail("raw < in character data");
            if (raw[i] != '&') {
                out += raw[i];
                continue;
            }
            const auto end = raw.find(';', i);
            if (end == std::string::npos) fail("unterminated entity");
            const std::string entity = raw.substr(i + 1, end - i - 1);
            static const std::map<std::string, char> named = {
                {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
            if (named.count(entity)) {
                out += named.at(entity);
            } else if (entity.size() > 1 && entity[0] == '#') {
                const long code = std::stol(entity.substr(1));
                if (code != 9 && code != 10 && code != 13 && code < 0x20)
                    fail("forbidden character reference");
                out += static_cast<char>(code);
            } else {
                fail("unknown entity &" + entity + ";");
            }
            i = end;
        }
        return out;
    }
    Element element() {
        if (text_[position_] != '<') fail("expected <");
        ++position_;
        Element result;
        result.name = name();
        while (true) {
            skip_space();
            if (text_.compare(position_, 2, "/>") == 0) {
                position_ += 2;
                return result;
            }
            if (text_[position_] == '>') {
                ++position_;
                break;
            }
            const std::string attribute = name();
            if (text_[position_] != '=' || text_[position_ + 1] != '"') fail("expected =\"");
            position_ += 2;
            const auto end = text_.find('"', position_);
            if (end == std::string::npos) fail("unterminated attribute");
            if (result.attributes.count(attribute)) fail("duplicate attribute " + attribute);
            result.attributes[attribute] = unescape(text_.substr(position_, end - position_));
            position_ = end + 1;
        }
        while (true) {
            const auto next = text_.find('<', position_);
            if (next == std::string::npos) fail("unclosed element " + result.name);
            result.text += unescape(text_.substr(position_, next - position_));
            position_ = next;
            if (text_.compare(position_, 2, "</") == 0) {
                position_ += 2;
                if (name() != result.name) fail("mismatched closing tag for " + result.name);
                if (text_[position_] != '>') fail("expected >");
                ++position_;
                return result;
            }
            result.children.push_back(element());
        }
    }

    const std::string& text_;
    std::size_t position_ = 0;
};

TEST(JunitXml, WellFormedWithSuitesPerTierAndRightCounts) {
    auto run = make_full_run();
    run.complete = true;
    run.cases.push_back(make_case("crash", "full", Verdict::crashed, "device lost"));
    run.cases.push_back(make_case("slow", "full", Verdict::timed_out, "over 60 s"));
    run.cases.push_back(make_case("surprise", "smoke", Verdict::unexpected_pass, "known driver bug fixed?"));
    run.cases.push_back(make_case("broken", "smoke", Verdict::error, "case file invalid"));
    run.cases.push_back(make_case("known", "full", Verdict::expected_failure, "driver bug 123"));
    const auto xml = junit_xml(run);
    const Element root = XmlReader(xml).document();
    ASSERT_EQ(root.name, "testsuites");
    EXPECT_EQ(root.attributes.at("tests"), "8");
    EXPECT_EQ(root.attributes.at("failures"), "4");  // failed, crashed, timed_out, unexpected_pass
    EXPECT_EQ(root.attributes.at("errors"), "1");
    EXPECT_FALSE(root.attributes.count("skipped"));  // not an attribute of <testsuites> in junit-10.xsd
    ASSERT_EQ(root.children.size(), 2u);
    const Element& smoke = root.children[0];
    const Element& full = root.children[1];
    EXPECT_EQ(smoke.attributes.at("name"), "smoke");
    EXPECT_EQ(smoke.all("testcase").size(), 4u);
    EXPECT_EQ(smoke.attributes.at("failures"), "2");
    EXPECT_EQ(smoke.attributes.at("errors"), "1");
    EXPECT_EQ(full.attributes.at("name"), "full");
    EXPECT_EQ(full.all("testcase").size(), 4u);
    EXPECT_EQ(full.attributes.at("failures"), "2");
    EXPECT_EQ(full.attributes.at("skipped"), "1");
    EXPECT_EQ(root.all("failure").size(), 4u);
    EXPECT_EQ(root.all("error").size(), 1u);
    EXPECT_EQ(root.all("skipped").size(), 1u);
    EXPECT_EQ(root.all("skipped")[0]->attributes.at("message"), "VK_NV_ray_tracing_motion_blur absent");
}

TEST(JunitXml, FailureCarriesReasonAndFirstMismatchesEscaped) {
    auto run = make_full_run();
    const Element root = XmlReader(junit_xml(run)).document();
    const Element* failed = nullptr;
    for (const auto* testcase : root.all("testcase")) {
        if (testcase->attributes.at("name") == "basic_triangles") failed = testcase;
    }
    ASSERT_NE(failed, nullptr);
    EXPECT_EQ(failed->attributes.at("classname"), "asbench.smoke");
    EXPECT_EQ(failed->attributes.at("time"), "3.500000");
    EXPECT_FALSE(failed->attributes.count("file"));  // junit-10.xsd has none: the file is in system-out
    ASSERT_EQ(failed->children.size(), 2u);
    EXPECT_EQ(failed->children[1].name, "system-out");
    EXPECT_NE(failed->children[1].text.find("file: cases/smoke/basic_triangles.json"), std::string::npos);
    const Element& failure = failed->children[0];
    EXPECT_EQ(failure.name, "failure");
    EXPECT_EQ(failure.attributes.at("message"), "2 rays <hit> the wrong & \"primitive\"");
    EXPECT_EQ(failure.attributes.at("type"), "failed");
    EXPECT_NE(failure.text.find("failed: 2 rays <hit> the wrong & \"primitive\"\n"), std::string::npos);
    EXPECT_NE(
        failure.text.find("batch b0 ray 12 closest_hit.primitive_id [R5.5 closest hit]: expected t in "
                          "[1.0, 1.0000002] <within 4 ulps> & \"near\", observed t = 1.5; reproduce: origin"),
        std::string::npos)
        << failure.text;
    EXPECT_NE(failure.text.find("validation: VUID-vkCmdTraceRaysKHR-None-02699: <descriptor>"),
              std::string::npos);
}

const Element* testcase_named(const Element& root, const std::string& name) {
    for (const auto* testcase : root.all("testcase"))
        if (testcase->attributes.at("name") == name) return testcase;
    return nullptr;
}

TEST(JunitXml, RegressionIsAFailureAndWarningsAreShownWithoutFailing) {
    auto run = make_full_run();
    run.complete = true;
    auto slower = make_case("slower_trace", "perf", Verdict::regressed, "");
    result::MetricChange change;
    change.metric = "trace:ortho_1m";
    change.against = "baseline lavapipe-25.0.7 (3 runs)";
    change.model = "run-to-run noise";
    change.relative_change = 0.352;
    change.ci_low = 0.2;
    change.ci_high = 0.51;
    change.p_value = 0.0012;
    change.threshold = 0.05;
    slower.changes.push_back(change);
    auto faster = change;
    faster.metric = "blas_build:grid";
    faster.regression = false;
    faster.relative_change = -0.2;
    slower.changes.push_back(faster);
    run.cases.push_back(slower);
    auto fan = make_case("closed_fan", "stress", Verdict::warned, "");
    compare::BatchVerdict batch;
    batch.warnings = 1126;
    batch.warnings_by_rule["R2.1 watertightness"] = 1126;
    fan.batches.push_back(batch);
    run.cases.push_back(fan);
    const Element root = XmlReader(junit_xml(run)).document();

    const Element* regressed = testcase_named(root, "slower_trace");
    ASSERT_NE(regressed, nullptr);
    ASSERT_EQ(regressed->children.size(), 2u);
    const Element& failure = regressed->children[0];
    EXPECT_EQ(failure.name, "failure");
    EXPECT_EQ(failure.attributes.at("type"), "regression");
    EXPECT_EQ(failure.attributes.at("message"), "regressed (trace:ortho_1m +35.2%)");
    EXPECT_NE(failure.text.find("regression: trace:ortho_1m +35.2% (99% interval +20.0% to +51.0%, p = 0.0012, "
                                "threshold 5%, run-to-run noise) against baseline lavapipe-25.0.7 (3 runs)"),
              std::string::npos)
        << failure.text;
    EXPECT_NE(regressed->children[1].text.find("improvement: blas_build:grid -20.0%"), std::string::npos);

    const Element* warned = testcase_named(root, "closed_fan");
    ASSERT_NE(warned, nullptr);
    ASSERT_EQ(warned->children.size(), 1u);  // no failure
    EXPECT_EQ(warned->children[0].name, "system-out");
    EXPECT_NE(warned->children[0].text.find("warned: 1126 warnings: R2.1 watertightness"), std::string::npos)
        << warned->children[0].text;
    const Element* perf = nullptr;
    for (const auto& suite : root.children)
        if (suite.attributes.at("name") == "perf") perf = &suite;
    ASSERT_NE(perf, nullptr);
    EXPECT_EQ(perf->attributes.at("failures"), "1");
}

TEST(JunitXml, ControlCharactersAndMarkupInNamesStayWellFormed) {
    result::RunResult run;
    run.run_id = "r<1>";
    run.device.name = "gpu \"quoted\" & 'single'";
    run.cases.push_back(
        make_case("a<b>&\"c\"\x01\x1f\tend", "tier&<", Verdict::failed, "line1\nline2\r\x07 bell"));
    const auto xml = junit_xml(run);
    const Element root = XmlReader(xml).document();  // throws on anything malformed
    const auto testcases = root.all("testcase");
    ASSERT_EQ(testcases.size(), 1u);
    EXPECT_EQ(testcases[0]->attributes.at("name"), "a<b>&\"c\"\\x01\\x1F\tend");
    EXPECT_EQ(root.children[0].attributes.at("name"), "tier&<");
    EXPECT_EQ(testcases[0]->children[0].attributes.at("message"), "line1\nline2\r\\x07 bell");
    EXPECT_EQ(xml.find('\x01'), std::string::npos);
    EXPECT_EQ(xml.find('\x07'), std::string::npos);
}

TEST(JunitXml, IncompleteRunAddsAnError) {
    auto run = make_full_run();
    ASSERT_FALSE(run.complete);
    const Element root = XmlReader(junit_xml(run)).document();
    EXPECT_EQ(root.attributes.at("tests"), "4");
    EXPECT_EQ(root.attributes.at("errors"), "1");
    const Element& last = root.children.back();
    EXPECT_EQ(last.attributes.at("name"), "asbench.run");
    const auto errors = last.all("error");
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_NE(errors[0]->attributes.at("message").find("INCOMPLETE"), std::string::npos);
    bool marked = false;
    for (const auto* property : root.all("property")) {
        marked = marked || (property->attributes.at("name") == "complete" &&
                            property->attributes.at("value") == "false");
    }
    EXPECT_TRUE(marked);
}

TEST(JunitXml, EmptyRunIsWellFormed) {
    result::RunResult run;
    const Element root = XmlReader(junit_xml(run)).document();
    EXPECT_EQ(root.attributes.at("tests"), "0");
    EXPECT_TRUE(root.children.empty());
}

}  // namespace
}  // namespace asb::report
