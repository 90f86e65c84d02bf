// Merging shard results of one device into one run.

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <stdexcept>

#include "report/report.hpp"

namespace asb::report {

namespace {

using result::DeviceIdentity;
using result::RunResult;

bool same_device(const DeviceIdentity& a, const DeviceIdentity& b) {
    return a == b;
}

std::string describe(const DeviceIdentity& device) {
    return "\"" + device.name + "\" driver \"" + device.driver_name + " " + device.driver_version +
           "\" uuid " + device.driver_uuid;
}

// Seconds since the epoch of "YYYY-MM-DDTHH:MM:SS[.fraction]Z" (or +00:00); none for anything else.
std::optional<double> parse_utc(const std::string& text) {
    int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, consumed = 0;
    if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &year, &month, &day, &hour, &minute, &second,
                    &consumed) != 6 ||
        consumed != 19) {
        return std::nullopt;
    }
    std::size_t position = 19;
    double fraction = 0;
    if (position < text.size() && text[position] == '.') {
        double scale = 0.1;
        ++position;
        const std::size_t digits_start = position;
        while (position < text.size() && text[position] >= '0' && text[position] <= '9') {
            fraction += (text[position] - '0') * scale;
            scale /= 10;
            ++position;
        }
        if (position == digits_start) return std::nullopt;
    }
    const std::string zone = text.substr(position);
    if (zone != "Z" && zone != "+00:00") return std::nullopt;
    if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60)
        return std::nullopt;
    std::tm calendar{};
    calendar.tm_year = year - 1900;
    calendar.tm_mon = month - 1;
    calendar.tm_mday = day;
    calendar.tm_hour = hour;
    calendar.tm_min = minute;
    calendar.tm_sec = second;
    return static_cast<double>(timegm(&calendar)) + fraction;
}

std::string part_name(const RunResult& shard) {
    return "shard " + std::to_string(shard.shard->index) + "/" + std::to_string(shard.shard->count) + " (" +
           shard.run_id + ")";
}

// Whether the shards are the parts of one selection, each once: differing selections or builds
// throw; missing parts are returned (as indices).
std::vector<uint32_t> check_manifests(const std::vector<RunResult>& shards, std::vector<std::string>& notes) {
    const RunResult* first = nullptr;
    std::size_t without = 0;
    for (const auto& shard : shards) {
        if (!shard.shard) {
            ++without;
            continue;
        }
        if (!first) {
            first = &shard;
            continue;
        }
        const auto& a = *first->shard;
        const auto& b = *shard.shard;
        if (a.count != b.count)
            throw std::invalid_argument("merge: " + part_name(shard) + " splits its selection into " +
                                        std::to_string(b.count) + " shards, " + part_name(*first) + " into " +
                                        std::to_string(a.count));
        if (a.selected_cases != b.selected_cases || a.selection_digest != b.selection_digest)
            throw std::invalid_argument("merge: " + part_name(shard) + " and " + part_name(*first) +
                                        " are shards of different selections (" + std::to_string(b.selected_cases) +
                                        " and " + std::to_string(a.selected_cases) +
                                        " cases, or other case files: other --tier, --filter or cases)");
        if (!first->asbench_commit.empty() && !shard.asbench_commit.empty() &&
            first->asbench_commit != shard.asbench_commit)
            throw std::invalid_argument("merge: " + part_name(shard) + " was run by the build of commit " +
                                        shard.asbench_commit + ", " + part_name(*first) + " by " +
                                        first->asbench_commit);
    }
    if (!first) return {};
    if (without > 0)
        throw std::invalid_argument("merge: " + std::to_string(without) + " of the runs are not shards (no --shard), " +
                                    part_name(*first) + " is");
    std::vector<int> seen(first->shard->count, -1);
    for (std::size_t i = 0; i < shards.size(); ++i) {
        const auto index = shards[i].shard->index;
        if (seen[index] >= 0)
            throw std::invalid_argument("merge: " + part_name(shards[i]) + " is given twice (also " +
                                        shards[static_cast<std::size_t>(seen[index])].run_id + ")");
        seen[index] = static_cast<int>(i);
    }
    std::vector<uint32_t> missing;
    for (uint32_t k = 0; k < seen.size(); ++k)
        if (seen[k] < 0) missing.push_back(k);
    if (!missing.empty()) {
        std::string list;
        for (const auto k : missing) list += (list.empty() ? "" : ", ") + std::to_string(k);
        notes.push_back("merge: " + std::to_string(shards.size()) + " of " + std::to_string(first->shard->count) +
                        " shards: shard(s) " + list + " missing; the merged run is incomplete");
    }
    return missing;
}

}  // namespace

RunResult merge_runs(const std::vector<RunResult>& shards, std::vector<std::string>* notes) {
    if (shards.empty()) throw std::invalid_argument("merge: no shard results to merge");

    // The earliest shard (by start time when all read, else the first) gives the run identity.
    std::vector<std::optional<double>> starts;
    bool all_times = true;
    for (const auto& shard : shards) {
        starts.push_back(parse_utc(shard.started_utc));
        all_times = all_times && starts.back().has_value();
    }
    std::size_t earliest = 0;
    if (all_times) {
        for (std::size_t i = 1; i < shards.size(); ++i) {
            if (*starts[i] < *starts[earliest]) earliest = i;
        }
    }

    const RunResult& first = shards[earliest];
    RunResult merged;
    merged.schema_version = result::results_schema_version;
    merged.run_id = first.run_id;
    merged.started_utc = first.started_utc;
    merged.asbench_version = first.asbench_version;
    merged.device = first.device;
    merged.complete = true;
    // The manifests first: a shard given twice or of another selection is named as such, not as
    // the duplicate cases it implies.
    std::vector<std::string> manifest_notes;
    const auto missing_shards = check_manifests(shards, manifest_notes);

    std::map<std::string, std::size_t> shard_of_case;
    double duration_sum = 0, end = 0;
    for (std::size_t i = 0; i < shards.size(); ++i) {
        const auto& shard = shards[i];
        if (!same_device(shard.device, first.device)) {
            throw std::invalid_argument("merge: shard " + std::to_string(i) + " (" + shard.run_id +
                                        ") ran on " + describe(shard.device) + ", shard " +
                                        std::to_string(earliest) + " (" + first.run_id + ") on " +
                                        describe(first.device));
        }
        if (shard.asbench_version != first.asbench_version) {
            throw std::invalid_argument("merge: shard " + std::to_string(i) + " is asbench " +
                                        shard.asbench_version + ", shard " + std::to_string(earliest) +
                                        " is " + first.asbench_version);
        }
        for (const auto& case_result : shard.cases) {
            auto [where, inserted] = shard_of_case.emplace(case_result.name, i);
            if (!inserted) {
                throw std::invalid_argument("merge: case \"" + case_result.name + "\" is in input " +
                                            std::to_string(where->second + 1) + " (" + shards[where->second].run_id +
                                            ") and in input " + std::to_string(i + 1) + " (" + shard.run_id + ")");
            }
            merged.cases.push_back(case_result);
        }
        merged.complete = merged.complete && shard.complete;
        duration_sum += shard.duration_seconds;
        if (all_times) end = std::max(end, *starts[i] + shard.duration_seconds);
        if (!shard.command_line.empty() &&
            merged.command_line.find(shard.command_line) == std::string::npos) {
            merged.command_line += (merged.command_line.empty() ? "" : "\n") + shard.command_line;
        }
    }
    merged.duration_seconds = all_times ? end - *starts[earliest] : duration_sum;
    merged.asbench_commit = first.asbench_commit;
    if (shards.size() == 1) merged.shard = first.shard;  // still the one part
    if (!missing_shards.empty()) merged.complete = false;
    if (notes) notes->insert(notes->end(), manifest_notes.begin(), manifest_notes.end());
    std::sort(merged.cases.begin(), merged.cases.end(),
              [](const result::CaseResult& a, const result::CaseResult& b) { return a.name < b.name; });
    return merged;
}

}  // namespace asb::report
