// Shrinking a failing case to a minimal one that still fails the same way (delta debugging,
// greedy): fewer ray batches, instances, BLASes, geometries, primitives and rays; simpler
// layouts (no firstVertex, offsets, strides, indices, geometry transform, odd vertex format);
// flags cleared one at a time; fields back to their defaults; numbers rounded toward short ones.
// Each step keeps a candidate only where the judge says it still shows the failure, and only
// candidates the loader accepts are judged, so the result is a valid case. No Vulkan: the judge
// is a function (the fuzzer's runs the device and the reference; the unit test's is a fake).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/case_model.hpp"

namespace asb::fuzz {

// For each candidate, in order: does it still show the failure? The judge may stop at the first
// that does and answer false for the rest.
using Judge = std::function<std::vector<bool>(const std::vector<model::Case>&)>;

struct ShrinkOptions {
    size_t max_candidates = 2000;  // judged, in all
    size_t chunk = 8;              // candidates per judge call
    // Rays that failed (batch name, ray index): tried first, alone.
    std::vector<std::pair<std::string, uint32_t>> failing_rays;
};

struct ShrinkStats {
    uint64_t candidates_judged = 0;
    uint64_t judge_calls = 0;
    uint64_t steps_taken = 0;  // candidates accepted
    bool budget_exhausted = false;
};

// The size of a case, as the reproducer's bounds count it (primitives: those the builds take).
struct CaseCounts {
    size_t instances = 0, blases = 0, geometries = 0, primitives = 0, batches = 0, rays = 0;
};
CaseCounts case_counts(const model::Case& c);

// Whether the case writer's text of `c` loads back without an error (every candidate must).
bool loads_back(const model::Case& c);

// Every one-step simplification of `c` that the loader accepts and that is smaller than `c`
// (case_complexity), coarse ones first.
std::vector<model::Case> shrink_candidates(const model::Case& c);

// What shrinking reduces: the structure (counts and features) first, then the text's length.
std::pair<size_t, size_t> case_complexity(const model::Case& c);

model::Case shrink(const model::Case& failing, const Judge& judge, const ShrinkOptions& options, ShrinkStats& stats);

}  // namespace asb::fuzz
