// results.json: writing and reading the versioned schema documented in reports/README.md. The
// fields are described once, in report/results_fields.hpp; this file holds the error style.

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/json_cursor.hpp"
#include "io/json_fields.hpp"
#include "report/report.hpp"
#include "report/results_fields.hpp"

namespace asb::report {

namespace {

using Json = nlohmann::ordered_json;
using result::RunResult;

using Cursor = io::json::PointerCursor;

}  // namespace

std::string results_to_json(const RunResult& run) {
    const Json document = io::fields::write<Json>(run);
    // Invalid UTF-8 (a driver string, say) is replaced by U+FFFD rather than failing the report.
    return document.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

RunResult results_from_json(std::string_view text, const std::string& file_label) {
    Json document;
    try {
        document = Json::parse(text.begin(), text.end());
    } catch (const Json::parse_error& error) {
        throw std::runtime_error(file_label + ": not valid JSON (byte " + std::to_string(error.byte) +
                                 "): " + error.what());
    }
    const Cursor root(file_label, document, "");
    const Cursor version = root.member("schema_version");
    const int schema = version.integer();
    if (schema < result::oldest_readable_results_schema_version || schema > result::results_schema_version) {
        version.fail("schema version " + std::to_string(schema) + " is not supported (this asbench reads versions " +
                     std::to_string(result::oldest_readable_results_schema_version) + " to " +
                     std::to_string(result::results_schema_version) + ")");
    }
    RunResult run;
    io::fields::read(root, run);
    run.schema_version = result::results_schema_version;  // as it is held now, and would be written
    if (run.shard && (run.shard->count == 0 || run.shard->index >= run.shard->count))
        root.member("shard").fail("shard index " + std::to_string(run.shard->index) + " of " +
                                  std::to_string(run.shard->count) + ": expected 0 <= index < count");
    return run;
}

}  // namespace asb::report
