// Baseline files: JSON text in and out, with errors that say which file and which field.
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "baseline/baseline.hpp"
#include "io/atomic_file.hpp"
#include "io/bounded_read.hpp"
#include "io/json_double.hpp"
#include "result/device_json.hpp"

namespace asb::baseline {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view format_name = "asbench-baseline";

Json double_to_json(double value) {
    return io::double_to_json<Json>(value);
}

Json exact_to_json(const ExactValue& value) {
    if (const uint64_t* integer = std::get_if<uint64_t>(&value)) return *integer;
    return double_to_json(std::get<double>(value));
}

Json timing_to_json(const std::vector<TimingRun>& runs) {
    Json list = Json::array();
    for (const TimingRun& run : runs)
        list.push_back(Json{{"run_id", run.run_id},
                            {"median", double_to_json(run.median)},
                            {"ci_low", double_to_json(run.ci_low)},
                            {"ci_high", double_to_json(run.ci_high)},
                            {"sample_count", run.sample_count}});
    return Json{{"runs", std::move(list)}};
}

Json case_to_json(const BaselineCase& entry) {
    Json metrics = Json::object(), facts = Json::object(), timings = Json::object();
    for (const auto& [name, value] : entry.exact_metrics) metrics[name] = exact_to_json(value);
    for (const auto& [name, value] : entry.facts) facts[name] = value;
    for (const auto& [name, runs] : entry.timings) timings[name] = timing_to_json(runs);
    return Json{{"verdict", std::string(result::to_string(entry.verdict))},
                {"reason", entry.reason},
                {"exact_metrics", std::move(metrics)},
                {"facts", std::move(facts)},
                {"timings", std::move(timings)}};
}

// Reads one JSON value with the path to it, so that every error names the file and the field.
class Reader {
  public:
    Reader(std::string_view source, const Json& value, std::string path)
        : source_(source), value_(value), path_(std::move(path)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw BaselineError(std::string(source_) + ": " + (path_.empty() ? "" : path_ + ": ") + what);
    }

    const Json& value() const { return value_; }

    Reader member(std::string_view name) const {
        require_object();
        auto found = value_.find(name);
        if (found == value_.end()) fail("missing \"" + std::string(name) + "\"");
        return Reader(source_, *found, child_path(name));
    }
    bool has(std::string_view name) const {
        require_object();
        return value_.contains(name);
    }

    // Every member of an object, in file order, with its path.
    template <typename Visit>
    void for_each_member(Visit visit) const {
        require_object();
        for (auto it = value_.begin(); it != value_.end(); ++it)
            visit(it.key(), Reader(source_, it.value(), child_path("\"" + it.key() + "\"")));
    }
    template <typename Visit>
    void for_each_element(Visit visit) const {
        if (!value_.is_array()) fail("expected an array, found " + std::string(value_.type_name()));
        for (size_t i = 0; i < value_.size(); ++i)
            visit(Reader(source_, value_[i], path_ + "[" + std::to_string(i) + "]"));
    }

    std::string string() const {
        if (!value_.is_string()) fail("expected a string, found " + std::string(value_.type_name()));
        return value_.get<std::string>();
    }
    uint64_t unsigned_integer() const {
        if (!value_.is_number_unsigned()) fail("expected a non-negative integer, found " + describe_value());
        return value_.get<uint64_t>();
    }
    int integer() const {
        if (!value_.is_number_integer()) fail("expected an integer, found " + describe_value());
        int64_t number = value_.get<int64_t>();
        if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
            fail("integer out of range: " + value_.dump());
        return static_cast<int>(number);
    }
    double real() const {
        if (value_.is_number()) return value_.get<double>();
        if (value_.is_string()) {
            if (auto special = io::double_from_json_string(value_.get_ref<const std::string&>()))
                return *special;
        }
        fail("expected a number (or \"inf\", \"-inf\", \"nan\"), found " + describe_value());
    }
    ExactValue exact() const {
        if (value_.is_number_unsigned()) return value_.get<uint64_t>();
        if (value_.is_number_integer()) fail("negative integers are not exact metrics: " + value_.dump());
        return real();
    }

  private:
    void require_object() const {
        if (!value_.is_object()) fail("expected an object, found " + std::string(value_.type_name()));
    }
    std::string child_path(std::string_view name) const {
        return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
    }
    std::string describe_value() const {
        std::string text = value_.dump();
        if (text.size() > 40) text = text.substr(0, 37) + "...";
        return std::string(value_.type_name()) + " " + text;
    }

    std::string_view source_;
    const Json& value_;
    std::string path_;
};

TimingRun read_timing_run(const Reader& reader, const std::string& run_id) {
    TimingRun run;
    run.run_id = run_id;
    run.median = reader.member("median").real();
    run.ci_low = reader.member("ci_low").real();
    run.ci_high = reader.member("ci_high").real();
    run.sample_count = reader.member("sample_count").unsigned_integer();
    return run;
}

// Schema 1 kept one run's summary (with its samples, which schema 2 does not need); schema 2 keeps
// each run's figure.
std::vector<TimingRun> read_timing(const Reader& reader, int schema_version, const std::string& source_run_id) {
    if (schema_version == 1) return {read_timing_run(reader, source_run_id)};
    std::vector<TimingRun> runs;
    reader.member("runs").for_each_element(
        [&](const Reader& run) { runs.push_back(read_timing_run(run, run.member("run_id").string())); });
    return runs;
}

BaselineCase read_case(const Reader& reader, int schema_version, const std::string& source_run_id) {
    BaselineCase entry;
    Reader verdict = reader.member("verdict");
    std::string verdict_name = verdict.string();
    std::optional<result::Verdict> parsed = result::verdict_from_string(verdict_name);
    if (!parsed) verdict.fail("unknown verdict \"" + verdict_name + "\"");
    entry.verdict = *parsed;
    entry.reason = reader.member("reason").string();
    reader.member("exact_metrics").for_each_member([&](const std::string& name, const Reader& value) {
        entry.exact_metrics.emplace(name, value.exact());
    });
    reader.member("facts").for_each_member(
        [&](const std::string& name, const Reader& value) { entry.facts.emplace(name, value.string()); });
    reader.member("timings").for_each_member([&](const std::string& name, const Reader& value) {
        entry.timings.emplace(name, read_timing(value, schema_version, source_run_id));
    });
    return entry;
}

uint32_t read_uint32(const Reader& reader) {
    uint64_t value = reader.unsigned_integer();
    if (value > std::numeric_limits<uint32_t>::max())
        reader.fail("does not fit 32 bits: " + std::to_string(value));
    return static_cast<uint32_t>(value);
}

}  // namespace

std::string to_json_text(const Baseline& baseline) {
    const result::DeviceIdentity& device = baseline.device;
    Json expected = Json::object(), cases = Json::object();
    for (const auto& [name, reason] : baseline.expected_failures) expected[name] = reason;
    for (const auto& [name, entry] : baseline.cases) cases[name] = case_to_json(entry);
    Json runs = Json::array();
    for (const SourceRun& run : baseline.runs)
        runs.push_back(Json{{"run_id", run.run_id},
                            {"started_utc", run.started_utc},
                            {"asbench_version", run.asbench_version},
                            {"complete", run.complete}});
    Json document{{"schema_version", baseline_schema_version},
                  {"format", format_name},
                  {"baseline_key", baseline.baseline_key},
                  {"device", result::device_identity_to_json<Json>(device)},
                  {"runs", std::move(runs)},
                  {"expected_failures", std::move(expected)},
                  {"cases", std::move(cases)}};
    return document.dump(2) + "\n";
}

Baseline parse_baseline(std::string_view json_text, std::string_view source) {
    Json document;
    try {
        document = Json::parse(json_text.begin(), json_text.end());
    } catch (const Json::parse_error& error) {
        throw BaselineError(std::string(source) + ": not valid JSON: " + error.what());
    }
    Reader root(source, document, "");
    if (!document.is_object())
        root.fail("expected a baseline object, found " + std::string(document.type_name()));
    Baseline baseline;
    if (!root.has("schema_version")) root.fail("missing \"schema_version\": not an asbench baseline");
    Reader version = root.member("schema_version");
    baseline.schema_version = version.integer();
    const int file_schema_version = baseline.schema_version;
    if (baseline.schema_version > baseline_schema_version)
        version.fail("version " + std::to_string(baseline.schema_version) +
                     " is newer than this asbench reads (" + std::to_string(baseline_schema_version) + ")");
    if (baseline.schema_version < 1)
        version.fail("version " + std::to_string(baseline.schema_version) + " is invalid");
    Reader format = root.member("format");
    if (format.string() != format_name)
        format.fail("expected \"" + std::string(format_name) + "\", found \"" + format.string() + "\"");

    baseline.baseline_key = root.member("baseline_key").string();
    Reader device = root.member("device");
    baseline.device.name = device.member("name").string();
    baseline.device.driver_name = device.member("driver_name").string();
    baseline.device.driver_info = device.member("driver_info").string();
    baseline.device.driver_version = device.member("driver_version").string();
    baseline.device.vendor_id = read_uint32(device.member("vendor_id"));
    baseline.device.device_id = read_uint32(device.member("device_id"));
    baseline.device.api_version = device.member("api_version").string();
    baseline.device.driver_uuid = device.member("driver_uuid").string();
    baseline.device.baseline_key = baseline.baseline_key;
    if (file_schema_version == 1) {
        Reader source_run = root.member("source_run");
        SourceRun run;
        run.run_id = source_run.member("run_id").string();
        run.started_utc = source_run.member("started_utc").string();
        run.asbench_version = source_run.member("asbench_version").string();
        baseline.runs.push_back(run);
    } else {
        root.member("runs").for_each_element([&](const Reader& entry) {
            SourceRun run;
            run.run_id = entry.member("run_id").string();
            run.started_utc = entry.member("started_utc").string();
            run.asbench_version = entry.member("asbench_version").string();
            Reader complete = entry.member("complete");
            if (!complete.value().is_boolean()) complete.fail("expected true or false");
            run.complete = complete.value().get<bool>();
            if (!run.complete) complete.fail("the baseline holds an incomplete run");
            baseline.runs.push_back(run);
        });
        if (baseline.runs.empty()) root.member("runs").fail("a baseline needs at least one run");
    }
    const std::string newest_run = baseline.runs.back().run_id;
    root.member("expected_failures").for_each_member([&](const std::string& name, const Reader& reason) {
        baseline.expected_failures.emplace(name, reason.string());
    });
    root.member("cases").for_each_member([&](const std::string& name, const Reader& entry) {
        baseline.cases.emplace(name, read_case(entry, file_schema_version, newest_run));
    });
    baseline.schema_version = baseline_schema_version;  // as it is held now, and would be written
    return baseline;
}

void write_baseline(const Baseline& baseline, const std::filesystem::path& path) {
    std::string text = to_json_text(baseline);
    try {
        io::write_file_atomically(path, text);
    } catch (const std::exception& error) {
        throw BaselineError("cannot write baseline " + path.string() + ": " + error.what());
    }
}

Baseline read_baseline(const std::filesystem::path& path) {
    std::string text;
    if (const auto problem = io::read_input_file(path, text); !problem.empty())
        throw BaselineError(path.string() + ": cannot read the baseline: " + problem);
    return parse_baseline(text, path.string());
}

}  // namespace asb::baseline
