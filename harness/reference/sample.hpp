// The reproducible sample of rays a trace checks (TraceOptions::sample). Internal to asb_reference.
#pragma once

#include <cstdint>
#include <vector>

namespace asb::reference {

// The rays a sample checks: the first `count` entries of a partial Fisher-Yates shuffle of 0..n-1
// (splitmix64 from `seed`), in increasing order. Only the displaced positions are stored, in a flat
// hash map, so the cost is O(count) rather than O(n).
std::vector<uint32_t> sample_rays(uint32_t n, uint32_t count, uint64_t seed);

}  // namespace asb::reference
