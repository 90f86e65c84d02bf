// What `asbench fuzz` writes: each finding's shrunk reproducer as a case file ready for cases/
// (findings/), fuzz.json (the campaign: cases, rays, signatures, times, sizes before and after
// shrinking, known or new), fuzz.md, and results.json / report.html of the reproducers' runs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fuzz/campaign.hpp"
#include "result/run_result.hpp"

namespace asb::cli {

struct FuzzReport {
    uint64_t seed = 0;
    std::string command_line, started_utc;
    result::DeviceIdentity device;
    std::vector<fuzz::KnownFailure> known;
    std::string known_note;
    fuzz::CampaignResult campaign;
    uint64_t validation_cases = 0;  // cases (shrink candidates included) with a validation message
    std::vector<std::string> validation_examples;  // "case: its first message", the first 20 cases
};

// The reproducer's file name under findings/.
std::string finding_file_name(size_t index, const fuzz::Finding& f);
// The reproducer as it is written: the case with a description that says what it shows.
std::string reproducer_text(const FuzzReport& report, const fuzz::Finding& f);

void write_fuzz_outputs(const std::filesystem::path& out, const FuzzReport& report);
void print_fuzz_summary(const std::filesystem::path& out, const FuzzReport& report);

}  // namespace asb::cli
