#include "runner/memory_estimate.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "io/text_format.hpp"
#include "probes/record.hpp"

namespace asb::runner {
namespace {

bool wants(const model::Case& c, model::ProbeSet set) {
    return std::find(c.check.probes.begin(), c.check.probes.end(), set) != c.check.probes.end();
}

uint64_t record_bytes_per_ray(const model::Case& c) {
    uint64_t bytes = sizeof(probes::HitRecord);
    if (wants(c, model::ProbeSet::builtins)) bytes += sizeof(probes::BuiltinsRecord);
    if (wants(c, model::ProbeSet::any_hit_log))
        bytes += probes::log_ray_bytes(c.check.any_hit_log_capacity.value_or(probes::default_log_capacity));
    if (wants(c, model::ProbeSet::positions)) bytes += sizeof(probes::PositionRecord);
    return bytes;
}

std::string counts_text(const scene::CaseCounts& n) {
    std::string text;
    auto add = [&](uint64_t count, const char* what) {
        if (count == 0) return;
        text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + what;
    };
    add(n.triangles, "triangles");
    add(n.aabbs, "AABBs");
    add(n.instances, "instances");
    add(n.rays, "rays");
    if (n.mesh_file_bytes > 0) text += (text.empty() ? "" : ", ") + io::format_bytes(n.mesh_file_bytes) + " of mesh files";
    return text;
}

}  // namespace

MemoryEstimate estimate_memory(const model::Case& c, const std::filesystem::path& case_dir) {
    MemoryEstimate e;
    e.counts = scene::count_case(c, case_dir);
    const auto& n = e.counts;
    const uint64_t structures = n.blas_primitives * structure_bytes_per_primitive;
    // Every structure at once (BLASes stay alive for the TLAS), the copies of compaction and
    // serialization, a rebuild beside each updated one, and the scratch of the largest build.
    const uint64_t copies = n.blas_primitives == 0 ? 0 : (n.structure_copies + n.updated_blases) * structures;
    const uint64_t tlas_copies = (c.tlas.compact ? 1 : 0) + (c.tlas.serialize ? 2 : 0) + (c.tlas.ops.clone ? 1 : 0);
    e.device_bytes = n.geometry_bytes + structures + copies + n.blas_primitives * scratch_bytes_per_primitive +
                     n.instances * ((1 + tlas_copies) * tlas_bytes_per_instance + tlas_scratch_bytes_per_instance) +
                     n.rays * (sizeof(model::Ray) + record_bytes_per_ray(c));
    e.host_bytes = (n.triangles + n.aabbs) * host_bytes_per_primitive + n.geometry_bytes + n.mesh_file_bytes +
                   n.instances * tlas_bytes_per_instance + n.rays * (host_bytes_per_ray + record_bytes_per_ray(c));
    return e;
}

uint64_t host_available_bytes() {
    std::ifstream in("/proc/meminfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("MemAvailable:", 0) != 0) continue;
        std::istringstream fields(line.substr(13));
        uint64_t kib = 0;
        if (fields >> kib) return kib * 1024;
    }
    return 0;
}

std::optional<std::string> memory_refusal(const MemoryEstimate& e, const MemoryLimits& limits) {
    const std::string what = "estimated from its counts (" + counts_text(e.counts) + ")";
    auto refuse = [&](const std::string& text) {
        return "too large for this machine: " + text + ", " + what + "; --memory-limit-mib and the README's "
               "\"Memory estimate\" say how it is judged";
    };
    const uint64_t both = e.device_bytes + e.host_bytes;
    if (limits.limit > 0 && both > limits.limit)
        return refuse(io::format_bytes(both) + " of device and host memory > the limit of " +
                      io::format_bytes(limits.limit));
    if (limits.device_is_host) {
        // Device memory is the host's: both come out of what is available.
        const uint64_t room = limits.host_available ? limits.host_available : limits.device_heap;
        if (room > 0 && both > room)
            return refuse(io::format_bytes(e.device_bytes) + " of device memory and " + io::format_bytes(e.host_bytes) +
                          " of host memory > " + io::format_bytes(room) + " available (the device is the CPU)");
        return std::nullopt;
    }
    if (limits.device_heap > 0 && e.device_bytes > limits.device_heap)
        return refuse(io::format_bytes(e.device_bytes) + " of device memory > the largest device-local heap, " +
                      io::format_bytes(limits.device_heap));
    if (limits.host_available > 0 && e.host_bytes > limits.host_available)
        return refuse(io::format_bytes(e.host_bytes) + " of host memory > " + io::format_bytes(limits.host_available) +
                      " available");
    return std::nullopt;
}

}  // namespace asb::runner
