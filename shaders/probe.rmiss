#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
#include "record.glsl"

// Miss probe: every miss shader of the table is this module with its own record index.
layout(shaderRecordEXT, std430) buffer MissRecord { uint missShaderIndex; };
layout(location = 0) rayPayloadInEXT uint payload;

void main() {
    uint index = rayIndex();
    atomicAdd(hits[index].missInvocations, 1u);
    hits[index].outcome = OUTCOME_MISS;
    hits[index].missShader = missShaderIndex;
#if PROBE_BUILTINS
    uint base = builtinsBase(STAGE_MISS);
    putLaunch(base);
    putU(base, BW_INCOMING_FLAGS, gl_IncomingRayFlagsEXT);
#if PROBE_CULL_MASK
    putU(base, BW_CULL_MASK, gl_CullMaskEXT);
#endif
    putV3(base, BW_WORLD_ORIGIN, gl_WorldRayOriginEXT);
    putV3(base, BW_WORLD_DIRECTION, gl_WorldRayDirectionEXT);
    putF(base, BW_TMIN, gl_RayTminEXT);
    putF(base, BW_TMAX, gl_RayTmaxEXT);
#endif
}
