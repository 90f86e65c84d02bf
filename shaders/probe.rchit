#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
#include "record.glsl"
#include "hit_common.glsl"

// Closest-hit probe: the committed hit of the ray.
hitAttributeEXT vec2 attributes;
layout(location = 0) rayPayloadInEXT uint payload;

void main() {
    uint index = rayIndex();
    atomicAdd(hits[index].closestHitInvocations, 1u);
    hits[index].outcome = OUTCOME_CLOSEST_HIT;
    hits[index].t = gl_HitTEXT;
    hits[index].primitiveId = uint(gl_PrimitiveID);
    hits[index].instanceId = uint(gl_InstanceID);
    hits[index].customIndex = uint(gl_InstanceCustomIndexEXT);
    hits[index].geometryIndex = uint(gl_GeometryIndexEXT);
    hits[index].hitKind = gl_HitKindEXT;
    hits[index].hitGroup = hitGroupIndex;
    hits[index].bary0 = attributes.x;
    hits[index].bary1 = attributes.y;
#if PROBE_POSITIONS
    if (hitIsTriangle())
        putPositions(index, POSITION_SLOT_COMMITTED, uint(gl_InstanceID), uint(gl_GeometryIndexEXT),
                     uint(gl_PrimitiveID), hitTriangleVertexPositionsStandIn);
#endif
#if PROBE_BUILTINS
    uint base = builtinsBase(STAGE_CLOSEST_HIT);
    putCandidateBuiltins(base);
    putU(base, BW_HIT_KIND, gl_HitKindEXT);
    putF(base, BW_HIT_T, gl_HitTEXT);
    putF(base, BW_ATTRIBUTES, attributes.x);
    putF(base, BW_ATTRIBUTES + 1u, attributes.y);
#endif
}
