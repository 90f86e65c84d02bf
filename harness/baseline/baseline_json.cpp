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
#include "io/json_fields.hpp"
#include "result/device_fields.hpp"

namespace asb::baseline {

// The fields of the baseline's structs (io/json_fields.hpp), each listed once, in file order. A
// timing's runs and the schema-1 layout are read in parse_baseline below.

// One run's figure of a timing, without the run it is of (schema 1 named it once for the file).
struct TimingFigure {
    template <class V>
    void operator()(V& v, TimingRun& run) const {
        v.field("median", run.median);
        v.field("ci_low", run.ci_low);
        v.field("ci_high", run.ci_high);
        v.field("sample_count", run.sample_count);
    }
};

template <class V>
void describe(V& v, TimingRun& run) {
    v.field("run_id", run.run_id);
    TimingFigure{}(v, run);
}

// Without the timings, which follow them (write_timings, read_timings).
template <class V>
void describe(V& v, BaselineCase& entry) {
    v.named("verdict", entry.verdict, [](result::Verdict verdict) { return result::to_string(verdict); },
            result::verdict_from_string, "verdict");
    v.field("reason", entry.reason);
    v.field("exact_metrics", entry.exact_metrics);
    v.field("facts", entry.facts);
}

// What schema 1 kept of its one source run.
struct SourceRunIdentity {
    template <class V>
    void operator()(V& v, SourceRun& run) const {
        v.field("run_id", run.run_id);
        v.field("started_utc", run.started_utc);
        v.field("asbench_version", run.asbench_version);
    }
};

template <class V>
void describe(V& v, SourceRun& run) {
    SourceRunIdentity{}(v, run);
    v.field("complete", run.complete);
}

namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view format_name = "asbench-baseline";

// A value of the document with its path ("cases.\"tri/basic\".timings"), so that every error
// names the file and the field (the cursor of io/json_fields.hpp).
class Reader {
  public:
    Reader(std::string_view source, const Json& value, std::string path)
        : source_(source), value_(&value), path_(std::move(path)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw BaselineError(std::string(source_) + ": " + (path_.empty() ? "" : path_ + ": ") + what);
    }

    const Json& value() const { return *value_; }

    void require_object() const {
        if (!value_->is_object()) fail("expected an object, found " + std::string(value_->type_name()));
    }
    Reader member(std::string_view name) const {
        require_object();
        auto found = value_->find(name);
        if (found == value_->end()) fail("missing \"" + std::string(name) + "\"");
        return Reader(source_, *found, child_path(name));
    }
    bool has(std::string_view name) const {
        require_object();
        return value_->contains(name);
    }
    bool is_null() const { return value_->is_null(); }

    // Every member of an object, in file order, with its path.
    template <typename Visit>
    void for_each_member(Visit visit) const {
        require_object();
        for (auto it = value_->begin(); it != value_->end(); ++it)
            visit(it.key(), Reader(source_, it.value(), child_path("\"" + it.key() + "\"")));
    }
    template <typename Visit>
    void for_each_element(Visit visit) const {
        if (!value_->is_array()) fail("expected an array, found " + std::string(value_->type_name()));
        for (size_t i = 0; i < value_->size(); ++i)
            visit(Reader(source_, (*value_)[i], path_ + "[" + std::to_string(i) + "]"));
    }

    std::string string() const {
        if (!value_->is_string()) fail("expected a string, found " + std::string(value_->type_name()));
        return value_->get<std::string>();
    }
    bool boolean() const {
        if (!value_->is_boolean()) fail("expected true or false");
        return value_->get<bool>();
    }
    uint64_t u64() const {
        if (!value_->is_number_unsigned()) fail("expected a non-negative integer, found " + describe_value());
        return value_->get<uint64_t>();
    }
    uint32_t u32() const {
        const uint64_t value = u64();
        if (value > std::numeric_limits<uint32_t>::max()) fail("does not fit 32 bits: " + std::to_string(value));
        return static_cast<uint32_t>(value);
    }
    int integer() const {
        if (!value_->is_number_integer()) fail("expected an integer, found " + describe_value());
        int64_t number = value_->get<int64_t>();
        if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
            fail("integer out of range: " + value_->dump());
        return static_cast<int>(number);
    }
    double real() const {
        if (value_->is_number()) return value_->get<double>();
        if (value_->is_string()) {
            if (auto special = io::double_from_json_string(value_->get_ref<const std::string&>()))
                return *special;
        }
        fail("expected a number (or \"inf\", \"-inf\", \"nan\"), found " + describe_value());
    }
    void read(ExactValue& value) const {
        if (value_->is_number_unsigned())
            value = value_->get<uint64_t>();
        else if (value_->is_number_integer())
            fail("negative integers are not exact metrics: " + value_->dump());
        else
            value = real();
    }

  private:
    std::string child_path(std::string_view name) const {
        return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
    }
    std::string describe_value() const {
        std::string text = value_->dump();
        if (text.size() > 40) text = text.substr(0, 37) + "...";
        return std::string(value_->type_name()) + " " + text;
    }

    std::string_view source_;
    const Json* value_;
    std::string path_;
};

// A timing's runs, as files hold them: {"runs": [...]}.
struct TimingRuns {
    template <class V>
    void operator()(V& v, std::vector<TimingRun>& runs) const {
        v.field("runs", runs);
    }
};

void write_timings(Json& out, const BaselineCase& entry) {
    Json timings = Json::object();
    for (const auto& [name, runs] : entry.timings) timings[name] = io::fields::write<Json>(runs, TimingRuns{});
    out["timings"] = std::move(timings);
}

// Schema 1 kept one run's summary (with its samples, which schema 2 does not need); schema 2 keeps
// each run's figure.
void read_timings(const Reader& reader, int schema_version, const std::string& source_run_id,
                  BaselineCase& entry) {
    reader.member("timings").for_each_member([&](const std::string& name, const Reader& value) {
        std::vector<TimingRun>& runs = entry.timings[name];
        if (schema_version == 1) {
            TimingRun run;
            run.run_id = source_run_id;
            io::fields::read(value, run, TimingFigure{});
            runs.push_back(run);
        } else {
            io::fields::read(value, runs, TimingRuns{});
        }
    });
}

}  // namespace

std::string to_json_text(const Baseline& baseline) {
    Json cases = Json::object();
    for (const auto& [name, entry] : baseline.cases) {
        Json out = io::fields::write<Json>(entry);
        write_timings(out, entry);
        cases[name] = std::move(out);
    }
    Json document{{"schema_version", baseline_schema_version},
                  {"format", format_name},
                  {"baseline_key", baseline.baseline_key},
                  {"device", io::fields::write<Json>(baseline.device)},
                  {"runs", io::fields::write<Json>(baseline.runs)},
                  {"expected_failures", io::fields::write<Json>(baseline.expected_failures)},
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
    const int file_schema_version = version.integer();
    if (file_schema_version > baseline_schema_version)
        version.fail("version " + std::to_string(file_schema_version) + " is newer than this asbench reads (" +
                     std::to_string(baseline_schema_version) + ")");
    if (file_schema_version < 1) version.fail("version " + std::to_string(file_schema_version) + " is invalid");
    Reader format = root.member("format");
    if (format.string() != format_name)
        format.fail("expected \"" + std::string(format_name) + "\", found \"" + format.string() + "\"");

    baseline.baseline_key = root.member("baseline_key").string();
    io::fields::read(root.member("device"), baseline.device);
    baseline.device.baseline_key = baseline.baseline_key;
    if (file_schema_version == 1) {
        io::fields::read(root.member("source_run"), baseline.runs.emplace_back(), SourceRunIdentity{});
    } else {
        const Reader runs = root.member("runs");
        runs.for_each_element([&](const Reader& entry) {
            io::fields::read(entry, baseline.runs.emplace_back());
            if (!baseline.runs.back().complete) entry.member("complete").fail("the baseline holds an incomplete run");
        });
        if (baseline.runs.empty()) runs.fail("a baseline needs at least one run");
    }
    const std::string newest_run = baseline.runs.back().run_id;
    io::fields::read(root.member("expected_failures"), baseline.expected_failures);
    root.member("cases").for_each_member([&](const std::string& name, const Reader& value) {
        BaselineCase& entry = baseline.cases[name];
        io::fields::read(value, entry);
        read_timings(value, file_schema_version, newest_run, entry);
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
