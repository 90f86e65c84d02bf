// What the probes write per ray, as plain C++ mirrors of shaders/record.glsl (std430).
// Read back by the Vulkan stage, judged by the comparator. No Vulkan, no JSON.
#pragma once

#include <cstdint>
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

// Invocation log: every any-hit and intersection invocation of a ray, in order, up to capacity.
inline constexpr uint32_t log_capacity = 16;
inline constexpr uint32_t log_kind_any_hit = 1;
inline constexpr uint32_t log_kind_intersection = 2;
struct LogEntry {
    uint32_t kind_and_geometry;  // kind << 24 | geometry index (24 bits)
    uint32_t instance_id;
    uint32_t primitive_id;
    float t;  // any-hit: gl_HitTEXT; intersection: the t it reported (or -1 when it reported none)
};
struct InvocationLog {
    uint32_t count;  // may exceed log_capacity; entries past it are lost
    uint32_t pad[3];
    LogEntry entries[log_capacity];
};
static_assert(sizeof(InvocationLog) == 16 + 16 * log_capacity);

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
    // The built-ins' cull_mask is gl_CullMaskEXT (the maintenance1 variant ran), not left 0.
    bool cull_mask_recorded = false;
};

}  // namespace asb::probes
