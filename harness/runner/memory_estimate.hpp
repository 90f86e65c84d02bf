// A case's memory, estimated from its counts (scene/counts.hpp) before its scene is generated, so
// that a case which cannot fit is skipped with the estimate instead of exhausting the machine
// (the worker of a 16k x 16k grid case was killed by lavapipe running out of memory).
//
// The figures per unit are upper ends of what was measured (the README's "Memory estimate" gives
// the measurements): structures 104 B per triangle on lavapipe 25.0 and 92 on the H200, TLASes
// 161 B per instance on the H200; build scratch 5 B per triangle and 68 B per instance on the H200
// (lavapipe builds on the host); the probe records of probes/record.hpp per ray; and on the host
// the scene (positions and indices, then the device's bytes), the reference's BVH and the records
// read back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "model/case_model.hpp"
#include "scene/counts.hpp"

namespace asb::runner {

inline constexpr uint64_t structure_bytes_per_primitive = 128;
inline constexpr uint64_t scratch_bytes_per_primitive = 64;
inline constexpr uint64_t tlas_bytes_per_instance = 192 + 64;  // the structure and the instance record
inline constexpr uint64_t tlas_scratch_bytes_per_instance = 96;
// The worker's own memory per primitive: the generated mesh (12 B per vertex, 12 per triangle),
// its encoded copy and staging buffers, the reference's double-precision triangles and BVH, and
// the build's inputs. Calibrated on lavapipe (README, "Memory estimate"): the worker's peak
// resident memory grew by 890 B per triangle between perf.grid_200k and perf.grid_1m, device
// memory included (lavapipe's device memory is the host's); this is that, less the device's part,
// with room to spare, so that the estimate errs towards refusing.
inline constexpr uint64_t host_bytes_per_primitive = 600;
inline constexpr uint64_t host_bytes_per_ray = 32 + 96;  // the ray and its expected result

struct MemoryEstimate {
    scene::CaseCounts counts;
    uint64_t device_bytes = 0;  // structures, scratch, geometry, rays and probe records
    uint64_t host_bytes = 0;    // the worker's own (excluding what a driver keeps for device memory)
};

MemoryEstimate estimate_memory(const model::Case& c, const std::filesystem::path& case_dir);

struct MemoryLimits {
    uint64_t device_heap = 0;     // the largest device-local heap; 0: unknown (not checked)
    uint64_t host_available = 0;  // MemAvailable of /proc/meminfo; 0: unknown (not checked)
    bool device_is_host = false;  // a CPU device (lavapipe): device memory is the host's
    uint64_t limit = 0;           // --memory-limit-mib: device and host together; 0: none
};

// MemAvailable from /proc/meminfo, 0 where it cannot be read.
uint64_t host_available_bytes();

// Why the estimate does not fit the limits ("estimated 61.2 GiB on the device (...) > the largest
// device-local heap, 23.5 GiB"), or nothing when it fits.
std::optional<std::string> memory_refusal(const MemoryEstimate& estimate, const MemoryLimits& limits);

}  // namespace asb::runner
