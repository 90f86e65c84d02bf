// Per-ray records written by the probes. Mirrors harness/probes/record.hpp (std430, 32-bit
// scalars only, so the C++ structs match without padding rules). Every stage finds its ray by
// the launch index and writes its fields directly; counters use atomics.
//
// Variant defines (set per compiled module, so a case compiles and binds only what it needs):
//   PROBE_BUILTINS   record every built-in of the stage into BuiltinsRecord
//   PROBE_LOG        append every any-hit / intersection invocation to InvocationLog
//   PROBE_CULL_MASK  read gl_CullMaskEXT (needs VK_KHR_ray_tracing_maintenance1)
//   PROBE_POSITIONS  record the fetched vertex positions of triangle hits into PositionRecord
//                    (VK_KHR_ray_tracing_position_fetch; see shaders/position_fetch.py)

#ifndef PROBE_BUILTINS
#define PROBE_BUILTINS 0
#endif
#ifndef PROBE_LOG
#define PROBE_LOG 0
#endif
#ifndef PROBE_CULL_MASK
#define PROBE_CULL_MASK 0
#endif
#ifndef PROBE_POSITIONS
#define PROBE_POSITIONS 0
#endif

#if PROBE_CULL_MASK
#extension GL_EXT_ray_cull_mask : require
#endif

#define OUTCOME_CLOSEST_HIT 1u
#define OUTCOME_MISS 2u

#define STAGE_RAYGEN 0u
#define STAGE_INTERSECTION 1u
#define STAGE_ANY_HIT 2u
#define STAGE_CLOSEST_HIT 3u
#define STAGE_MISS 4u

#define LOG_KIND_ANY_HIT 1u
#define LOG_KIND_INTERSECTION 2u

struct HitRecord {
    uint outcome;
    uint closestHitInvocations;
    uint missInvocations;
    float t;
    uint primitiveId;
    uint instanceId;
    uint customIndex;
    uint geometryIndex;
    uint hitKind;
    uint hitGroup;
    uint missShader;
    float bary0;
    float bary1;
    uint anyHitInvocations;
    uint intersectionInvocations;
    uint lastAnyHitPrimitive;
};

layout(std430, set = 0, binding = 2) buffer HitRecords { HitRecord hits[]; };

#if PROBE_BUILTINS
// 80 words per stage block; see StageBuiltins in record.hpp for the field order.
layout(std430, set = 0, binding = 3) buffer BuiltinsRecords { uint builtinWords[]; };
#define BUILTINS_STAGE_WORDS 80u
#define BUILTINS_RAY_WORDS (5u * BUILTINS_STAGE_WORDS)
#endif

#if PROBE_LOG
// A header of 4 words, word 0 the capacity of each ray's log (written by the host before each
// trace: check.any_hit_log_capacity), then per ray 4 header words (the count) + capacity entries
// of 4 words.
layout(std430, set = 0, binding = 4) buffer InvocationLogs { uint logWords[]; };
#endif

#if PROBE_POSITIONS
// Two slots of 16 words per ray (PositionRecord in record.hpp): 0 the candidate (any-hit, or the
// query's any-hit part), 1 the committed hit (closest-hit, or the query's closest-hit part).
layout(std430, set = 0, binding = 8) buffer PositionRecords { uint positionWords[]; };
#define POSITION_SLOT_CANDIDATE 0u
#define POSITION_SLOT_COMMITTED 1u
#define POSITION_SLOT_WORDS 16u
#define POSITION_RAY_WORDS (2u * POSITION_SLOT_WORDS)
void putPositions(uint ray, uint slot, uint instance, uint geometry, uint primitive, vec3 p[3]) {
    uint base = ray * POSITION_RAY_WORDS + slot * POSITION_SLOT_WORDS;
    atomicAdd(positionWords[base], 1u);
    positionWords[base + 1u] = instance;
    positionWords[base + 2u] = geometry;
    positionWords[base + 3u] = primitive;
    for (uint k = 0u; k < 3u; ++k)
        for (uint c = 0u; c < 3u; ++c) positionWords[base + 4u + 3u * k + c] = floatBitsToUint(p[k][c]);
}
#endif

// x + y * width + z * width * height: the batch's rays in launch order (3D launches included).
uint rayIndex() {
    return gl_LaunchIDEXT.x + gl_LaunchSizeEXT.x * (gl_LaunchIDEXT.y + gl_LaunchSizeEXT.y * gl_LaunchIDEXT.z);
}

#if PROBE_BUILTINS
// Word offsets inside a StageBuiltins block.
#define BW_INVOCATIONS 0u
#define BW_LAUNCH_ID 1u
#define BW_LAUNCH_SIZE 4u
#define BW_PRIMITIVE_ID 7u
#define BW_INSTANCE_ID 8u
#define BW_CUSTOM_INDEX 9u
#define BW_GEOMETRY_INDEX 10u
#define BW_HIT_KIND 11u
#define BW_INCOMING_FLAGS 12u
#define BW_CULL_MASK 13u
#define BW_WORLD_ORIGIN 14u
#define BW_WORLD_DIRECTION 17u
#define BW_OBJECT_ORIGIN 20u
#define BW_OBJECT_DIRECTION 23u
#define BW_TMIN 26u
#define BW_TMAX 27u
#define BW_HIT_T 28u
#define BW_ATTRIBUTES 29u
#define BW_OBJECT_TO_WORLD 31u
#define BW_WORLD_TO_OBJECT 43u
#define BW_OBJECT_TO_WORLD_3X4 55u
#define BW_WORLD_TO_OBJECT_3X4 67u

uint builtinsBase(uint stage) { return rayIndex() * BUILTINS_RAY_WORDS + stage * BUILTINS_STAGE_WORDS; }
void putU(uint base, uint word, uint v) { builtinWords[base + word] = v; }
void putF(uint base, uint word, float v) { builtinWords[base + word] = floatBitsToUint(v); }
void putV3(uint base, uint word, vec3 v) {
    putF(base, word, v.x);
    putF(base, word + 1u, v.y);
    putF(base, word + 2u, v.z);
}
void putLaunch(uint base) {
    atomicAdd(builtinWords[base + BW_INVOCATIONS], 1u);
    putU(base, BW_LAUNCH_ID, gl_LaunchIDEXT.x);
    putU(base, BW_LAUNCH_ID + 1u, gl_LaunchIDEXT.y);
    putU(base, BW_LAUNCH_ID + 2u, gl_LaunchIDEXT.z);
    putU(base, BW_LAUNCH_SIZE, gl_LaunchSizeEXT.x);
    putU(base, BW_LAUNCH_SIZE + 1u, gl_LaunchSizeEXT.y);
    putU(base, BW_LAUNCH_SIZE + 2u, gl_LaunchSizeEXT.z);
}
#endif

#if PROBE_LOG
void appendLog(uint kind, uint geometry, uint instance, uint primitive, float t) {
    uint capacity = logWords[0];
    uint base = 4u + rayIndex() * (4u + 4u * capacity);
    uint slot = atomicAdd(logWords[base], 1u);
    if (slot < capacity) {
        uint e = base + 4u + slot * 4u;
        logWords[e] = (kind << 24) | (geometry & 0xFFFFFFu);
        logWords[e + 1u] = instance;
        logWords[e + 2u] = primitive;
        logWords[e + 3u] = floatBitsToUint(t);
    }
}
#endif
