// A fuzz campaign: generate cases from consecutive seeds, run them (through a function the
// command line gives: the isolated worker, the device, the reference), and shrink each failure
// whose signature is new. Failures are grouped: a failure with the symptom of a finding and every
// feature its reproducer needs is counted as that finding again, not shrunk again. Known driver
// bugs (the baseline's expected failures, run once beside the campaign) are recognized by
// symptom and features. No Vulkan, no JSON.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fuzz/generate.hpp"
#include "fuzz/shrink.hpp"
#include "fuzz/signature.hpp"
#include "result/run_result.hpp"

namespace asb::fuzz {

// Runs the cases, in order, and returns their results (one per case). With `stop_at`, it may
// stop after the first result for which stop_at is true; the rest are then absent.
using CaseRunner = std::function<std::vector<result::CaseResult>(
    const std::vector<model::Case>& cases, const std::function<bool(const result::CaseResult&)>& stop_at)>;

// A known driver bug: an expected failure of the baseline, with the symptoms and features its
// case showed when run beside the campaign.
struct KnownFailure {
    std::string case_name, reason;
    std::vector<Symptom> symptoms;
    std::set<std::string> features;
};

// The features that say what a bug needs (layouts, formats, steps, flags), not where the
// scene happened to be: those a known failure's case must have for a finding to be that bug.
std::set<std::string> distinctive_features(const std::set<std::string>& features);
// The expected failure a finding is, or nullopt.
std::optional<std::string> match_known(const Signature& signature, const std::vector<KnownFailure>& known);
// Every failing symptom of a result (each failing check's, or the verdict's alone).
std::vector<Symptom> symptoms_of(const result::CaseResult& r);

struct CampaignOptions {
    uint64_t seed = 1;           // the first case's seed; case i has seed + i
    double seconds = 60;         // wall-clock budget, shrinking included
    uint64_t max_cases = 0;      // 0: until the time is spent; else exactly this many (deterministic)
    size_t batch = 16;           // cases per runner call
    GenerateOptions generate;
    ShrinkOptions shrink;
    std::vector<KnownFailure> known;
    std::function<void(const std::string&)> log;  // progress lines; may be empty
};

struct Finding {
    Signature signature;
    uint64_t seed = 0;              // of the first case that showed it
    model::Case original, reproducer;
    result::CaseResult reproducer_result;
    CaseCounts before, after;
    ShrinkStats shrink;
    double found_after_seconds = 0;  // since the campaign started
    double shrink_seconds = 0;
    uint64_t cases_before = 0;       // cases run before the one that showed it
    uint64_t occurrences = 1;        // failing cases attributed to it
    std::vector<uint64_t> seeds;     // of those cases (the first 20)
    std::optional<std::string> known_as;  // the baseline's expected failure it is
};

struct CampaignResult {
    uint64_t cases_run = 0, cases_failed = 0, cases_skipped = 0, rays_checked = 0;
    uint64_t first_seed = 0;
    double seconds = 0;
    bool complete = true;  // false: interrupted
    std::vector<Finding> findings;
};

CampaignResult run_campaign(const CampaignOptions& options, const CaseRunner& runner,
                            const std::function<bool()>& interrupted = {});

}  // namespace asb::fuzz
