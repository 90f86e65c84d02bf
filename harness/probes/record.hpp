// What the probes write per ray, as plain C++ mirrors of shaders/record.glsl (std430).
// Read back by the Vulkan stage, judged by the comparator. No Vulkan, no JSON.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace asb::probes {

// HitRecord.outcome
inline constexpr uint32_t outcome_unwritten = 0;  // neither closest-hit nor miss wrote it
inline constexpr uint32_t outcome_closest_hit = 1;
inline constexpr uint32_t outcome_miss = 2;

// Written for every ray by raygen from the payload that closest-hit / miss / any-hit fill.
struct HitRecord {
    uint32_t outcome;  // outcome_* ; unwritten after a hit with SkipClosestHitShader
    uint32_t closest_hit_invocations;
    uint32_t miss_invocations;
    float t;  // gl_HitTEXT in closest-hit
    uint32_t primitive_id;
    uint32_t instance_id;
    uint32_t custom_index;
    uint32_t geometry_index;
    uint32_t hit_kind;
    uint32_t hit_group;     // shader-record index of the hit group whose closest-hit ran
    uint32_t miss_shader;   // shader-record index of the miss shader that ran
    float barycentrics[2];  // hit attribute (triangles: barycentrics; AABBs: what the intersection probe
                            // reported)
    uint32_t any_hit_invocations;
    uint32_t intersection_invocations;
    uint32_t last_any_hit_primitive;  // primitive of the last any-hit (useful with SkipClosestHit)
};
static_assert(sizeof(HitRecord) == 64);

// Probe stages, the index of a StageBuiltins block inside a ray's BuiltinsRecord.
enum class Stage : uint32_t { raygen = 0, intersection = 1, any_hit = 2, closest_hit = 3, miss = 4 };
inline constexpr uint32_t stage_count = 5;

// Every built-in a stage can read, as the last invocation of that stage saw it.
// Fields a stage does not define are left 0.
struct StageBuiltins {
    uint32_t invocations;
    uint32_t launch_id[3];
    uint32_t launch_size[3];
    uint32_t primitive_id;
    uint32_t instance_id;
    uint32_t custom_index;
    uint32_t geometry_index;
    uint32_t hit_kind;
    uint32_t incoming_flags;
    uint32_t cull_mask;  // gl_CullMaskEXT when the maintenance1 variant runs, else 0
    float world_origin[3];
    float world_direction[3];
    float object_origin[3];
    float object_direction[3];
    float tmin;
    float tmax;                     // gl_RayTmaxEXT
    float hit_t;                    // gl_HitTEXT (any-hit, closest-hit)
    float attributes[2];            // hit attribute: barycentrics or the procedural attribute
    float object_to_world[12];      // gl_ObjectToWorldEXT (mat4x3), column-major: 4 columns of 3
    float world_to_object[12];      // gl_WorldToObjectEXT (mat4x3)
    float object_to_world_3x4[12];  // gl_ObjectToWorld3x4EXT (mat3x4), column-major: 3 columns of 4
    float world_to_object_3x4[12];  // gl_WorldToObject3x4EXT
    uint32_t pad;
};
static_assert(sizeof(StageBuiltins) == 80 * 4);

struct BuiltinsRecord {
    StageBuiltins stage[stage_count];
};

// Invocation log: every any-hit and intersection invocation of a ray, in order, up to its
// capacity (check.any_hit_log_capacity). On the device (shaders/record.glsl) the buffer holds a
// header of 4 words, word 0 the capacity, then per ray 4 words (the count, 3 unused) and
// `capacity` entries; read back, each ray's log keeps its count and the entries that fitted.
inline constexpr uint32_t default_log_capacity = 16;
inline constexpr uint32_t max_log_capacity = 1024;
inline constexpr uint32_t log_kind_any_hit = 1;
inline constexpr uint32_t log_kind_intersection = 2;
struct LogEntry {
    uint32_t kind_and_geometry;  // kind << 24 | geometry index (24 bits)
    uint32_t instance_id;
    uint32_t primitive_id;
    float t;  // any-hit: gl_HitTEXT; intersection: the t it reported (or -1 when it reported none)
};
static_assert(sizeof(LogEntry) == 16);
struct InvocationLog {
    uint32_t count = 0;             // invocations of the ray; above the capacity the log overflowed
    std::vector<LogEntry> entries;  // the first min(count, capacity), in order

    // One more invocation, kept while the log has room (what the probe's appendLog does).
    void append(const LogEntry& e, uint32_t capacity) {
        if (entries.size() < capacity) entries.push_back(e);
        ++count;
    }
    // The entries that `keep` accepts, count reduced by those dropped (a device that did not make them).
    template <typename Keep>
    uint32_t keep_only(Keep keep) {
        const size_t before = entries.size();
        std::erase_if(entries, [&](const LogEntry& e) { return !keep(e); });
        const auto dropped = static_cast<uint32_t>(before - entries.size());
        count -= dropped;
        return dropped;
    }
};
inline constexpr size_t log_header_bytes = 16;
inline constexpr size_t log_ray_bytes(uint32_t capacity) { return 16 + sizeof(LogEntry) * size_t{capacity}; }
inline constexpr size_t log_buffer_bytes(size_t rays, uint32_t capacity) {
    return log_header_bytes + rays * log_ray_bytes(capacity);
}

// The logs of `rays` rays from the bytes of the device's log buffer (log_buffer_bytes long).
inline std::vector<InvocationLog> read_logs(std::span<const std::byte> bytes, size_t rays, uint32_t capacity) {
    if (bytes.size() < log_buffer_bytes(rays, capacity))
        throw std::runtime_error("invocation log buffer of " + std::to_string(bytes.size()) + " bytes, " +
                                 std::to_string(log_buffer_bytes(rays, capacity)) + " expected");
    std::vector<InvocationLog> logs(rays);
    for (size_t r = 0; r < rays; ++r) {
        const std::byte* at = bytes.data() + log_header_bytes + r * log_ray_bytes(capacity);
        InvocationLog& log = logs[r];
        std::memcpy(&log.count, at, sizeof log.count);
        log.entries.resize(std::min(log.count, capacity));
        if (!log.entries.empty()) std::memcpy(log.entries.data(), at + 16, log.entries.size() * sizeof(LogEntry));
    }
    return logs;
}

// Fetched vertex positions (VK_KHR_ray_tracing_position_fetch), two slots per ray: the last
// triangle candidate whose any-hit ran (gl_HitTriangleVertexPositionsEXT in any-hit, or the query's
// candidate positions in its any-hit part) and the committed triangle hit whose closest-hit ran
// (closest-hit, or the query's committed positions). Written only by the positions variants.
inline constexpr uint32_t position_slot_candidate = 0;
inline constexpr uint32_t position_slot_committed = 1;
struct PositionSlot {
    uint32_t count;  // invocations that wrote the slot (the last one's values are kept)
    uint32_t instance_id;
    uint32_t geometry_index;
    uint32_t primitive_id;
    float vertices[9];  // V0, V1, V2 (x, y, z each), in object space
    uint32_t pad[3];
};
static_assert(sizeof(PositionSlot) == 16 * 4);
struct PositionRecord {
    PositionSlot slot[2];
};

// Everything one trace of one batch produced. Vectors are empty for probe sets not run.
struct BatchRecords {
    std::vector<HitRecord> hits;
    std::vector<BuiltinsRecord> builtins;
    std::vector<InvocationLog> logs;
    std::vector<PositionRecord> positions;
    uint32_t log_capacity = default_log_capacity;  // of each ray's log, when logs were recorded
    // The built-ins' cull_mask is gl_CullMaskEXT (the maintenance1 variant ran), not left 0.
    bool cull_mask_recorded = false;
};

}  // namespace asb::probes
