#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

using testing::make_full_run;

// The message of the runtime_error that reading `text` throws ("" when it does not throw).
std::string read_error(const std::string& text) {
    try {
        results_from_json(text, "reports/x/results.json");
    } catch (const std::runtime_error& error) {
        return error.what();
    }
    return "";
}

nlohmann::json full_document() {
    return nlohmann::json::parse(results_to_json(make_full_run()));
}

TEST(ResultsJson, EveryFieldRoundTrips) {
    const auto run = make_full_run();
    const auto text = results_to_json(run);
    const auto back = results_from_json(text, "memory");
    testing::expect_same_run(run, back);
    EXPECT_EQ(text, results_to_json(back));
}

TEST(ResultsJson, NonFiniteNumbersAreStringsAndOptionalsAreNull) {
    const auto document = full_document();
    const auto& metrics = document["cases"][1]["metrics"];
    EXPECT_EQ(metrics["not_a_number"], "nan");
    EXPECT_EQ(metrics["infinite"], "inf");
    EXPECT_EQ(metrics["minus_infinite"], "-inf");
    EXPECT_TRUE(document["cases"][1]["builds"][1]["compacted_size"].is_null());
    EXPECT_EQ(document["cases"][1]["builds"][0]["primitive_count"].get<uint64_t>(), 5'000'000'000ull);
    EXPECT_EQ(document["schema_version"], result::results_schema_version);
}

TEST(ResultsJson, AbsentOptionalReadsAsNone) {
    auto document = full_document();
    document["cases"][1]["builds"][0].erase("serialized_size");
    const auto back = results_from_json(document.dump(), "memory");
    EXPECT_FALSE(back.cases[1].builds[0].serialized_size.has_value());
    EXPECT_TRUE(back.cases[1].builds[0].compacted_size.has_value());
}

TEST(ResultsJson, ResultsWithoutPipelinesReusedReadAsZero) {
    auto document = full_document();
    for (auto& case_document : document["cases"]) case_document["ledger"].erase("pipelines_reused");
    const auto back = results_from_json(document.dump(), "memory");
    for (const auto& case_result : back.cases) EXPECT_EQ(case_result.ledger.pipelines_reused, 0u);
}

TEST(ResultsJson, WrongSchemaVersionNamesFileAndVersion) {
    auto document = full_document();
    document["schema_version"] = result::results_schema_version + 1;
    const auto message = read_error(document.dump());
    EXPECT_NE(message.find("reports/x/results.json"), std::string::npos) << message;
    EXPECT_NE(message.find("/schema_version"), std::string::npos) << message;
    EXPECT_NE(message.find("schema version " + std::to_string(result::results_schema_version + 1)),
              std::string::npos)
        << message;
    document["schema_version"] = "1";
    EXPECT_NE(read_error(document.dump()).find("/schema_version: expected an integer"), std::string::npos);
    document.erase("schema_version");
    EXPECT_NE(read_error(document.dump()).find("missing required key \"schema_version\""), std::string::npos);
}

TEST(ResultsJson, MalformedTextNamesFileAndPosition) {
    const auto text = results_to_json(make_full_run());
    const auto message = read_error(text.substr(0, text.size() / 2));
    EXPECT_NE(message.find("reports/x/results.json: not valid JSON (byte "), std::string::npos) << message;
    EXPECT_NE(read_error("[1, 2]").find("reports/x/results.json: /: expected an object"), std::string::npos);
}

TEST(ResultsJson, WrongTypesAndValuesNameTheirPointer) {
    struct Edit {
        std::function<void(nlohmann::json&)> change;
        std::string expected;
    };
    const std::vector<Edit> edits = {
        {[](auto& d) { d["cases"][1]["builds"][0]["primitive_count"] = "many"; },
         "reports/x/results.json: /cases/1/builds/0/primitive_count: expected an unsigned integer, got "
         "string"},
        {[](auto& d) { d["cases"][1]["builds"][0]["geometry_count"] = -1; },
         "/cases/1/builds/0/geometry_count: expected an unsigned integer, got a negative integer"},
        {[](auto& d) { d["device"]["vendor_id"] = 1ull << 33; },
         "/device/vendor_id: value does not fit 32 bits"},
        {[](auto& d) { d["cases"][2]["verdict"] = "green"; }, "/cases/2/verdict: unknown verdict \"green\""},
        {[](auto& d) { d["cases"][1]["batches"][0]["first_mismatches"][1]["severity"] = "fatal"; },
         "/cases/1/batches/0/first_mismatches/1/severity: unknown severity \"fatal\""},
        {[](auto& d) { d["cases"][1]["metrics"]["a/b~c"] = "lots"; },
         "/cases/1/metrics/a~1b~0c: expected a number or \"nan\", \"inf\", \"-inf\", got the string "
         "\"lots\""},
        {[](auto& d) { d["cases"][0].erase("ledger"); }, "/cases/0: missing required key \"ledger\""},
        {[](auto& d) { d["cases"][1]["timings"]["trace:b0"]["target_reached"] = 1; },
         "/cases/1/timings/trace:b0/target_reached: expected true or false"},
        {[](auto& d) { d["cases"] = nlohmann::json::object(); }, "/cases: expected an array, got object"},
        {[](auto& d) { d["cases"][1]["tags"][1] = 3; },
         "/cases/1/tags/1: expected a string, got unsigned integer"},
    };
    for (const auto& edit : edits) {
        auto document = full_document();
        edit.change(document);
        const auto message = read_error(document.dump());
        EXPECT_NE(message.find(edit.expected), std::string::npos)
            << "got: " << message << "\nwanted: " << edit.expected;
    }
}

TEST(ResultsJson, HandWrittenIntegersReadAsDoubles) {
    auto document = full_document();
    document["duration_seconds"] = 7;
    EXPECT_EQ(results_from_json(document.dump(), "memory").duration_seconds, 7.0);
}

TEST(ResultsJson, InvalidUtf8IsReplacedNotFatal) {
    auto run = make_full_run();
    run.device.driver_info = "bad \xFF byte";
    const auto back = results_from_json(results_to_json(run), "memory");
    EXPECT_EQ(back.device.driver_info, "bad \xEF\xBF\xBD byte");
}

}  // namespace
}  // namespace asb::report
