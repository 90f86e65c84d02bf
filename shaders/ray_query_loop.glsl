// The ray-query probe's loop, shared by every stage that runs it (probe.comp, probe_query.*):
// traces ray `index` of the batch with GL_EXT_ray_query and writes the same HitRecord (and
// invocation log) the pipeline probes write, so one comparator judges every stage. It plays the
// parts the pipeline's shaders play:
//   - any-hit: a non-opaque triangle candidate is confirmed, ignored or terminates the ray
//     according to the action of the hit group the SBT formula selects (R5.6), from the
//     hit-group table below; counted and logged like any-hit invocations;
//   - intersection: an AABB candidate computes the procedural shape of shaders/procedural.glsl
//     and generates the hit when it lies in [tmin, committed t]; custom report geometry issues its
//     reports in order as probe.rint does: each in [tmin, current t] is a hit (any-hit's part,
//     then generated at its t), and one that terminates, or any with TerminateOnFirstHit, ends
//     the primitive's reports;
//   - closest-hit / miss: the committed result is written unless the ray flags skip the
//     closest hit or the hit group has none, exactly when those shaders would have run.
// Pipeline skip flags have no ray-query equivalent; batches with them are traced through
// pipelines only.
//
// The including stage enables GL_EXT_ray_query and GL_GOOGLE_include_directive and, where the
// stage has none, defines gl_LaunchIDEXT / gl_LaunchSizeEXT (record.glsl's rayIndex() uses
// them; they may read `trace`). Bindings: 0 TLAS, 1 rays, 2 hit records, 4 log, 5 AABB table,
// 6 hit groups; push constants: the 32-byte block below.


struct Ray {
    vec4 originTmin;
    vec4 directionTmax;
};
layout(set = 0, binding = 0) uniform accelerationStructureEXT tlas;
layout(std430, set = 0, binding = 1) readonly buffer Rays { Ray rays[]; };
// Per hit group: bit 0 has a closest-hit, bit 1 has an any-hit, bits 8.. the any-hit action.
layout(std430, set = 0, binding = 6) readonly buffer HitGroups { uint hitGroupWords[]; };
layout(push_constant) uniform TraceParameters {
    uint rayFlags;
    uint cullMask;
    uint sbtRecordOffset;
    uint sbtRecordStride;
    uint missIndex;
    uint rayCount;
    uint hitGroupCount;
    uint launchWidth;  // fragment stage: pixels per row of the launch (the ray of pixel (x, y) is x + y * width)
} trace;

#include "record.glsl"
#include "procedural.glsl"
#include "aabb_table.glsl"

uint hitGroupOf(rayQueryEXT q, bool committed) {
    uint instanceOffset = committed ? rayQueryGetIntersectionInstanceShaderBindingTableRecordOffsetEXT(q, true)
                                    : rayQueryGetIntersectionInstanceShaderBindingTableRecordOffsetEXT(q, false);
    uint geometry = uint(committed ? rayQueryGetIntersectionGeometryIndexEXT(q, true)
                                   : rayQueryGetIntersectionGeometryIndexEXT(q, false));
    return instanceOffset + geometry * (trace.sbtRecordStride & 0xFu) + (trace.sbtRecordOffset & 0xFu);
}

#if PROBE_POSITIONS
// Stand-in for rayQueryGetIntersectionTriangleVertexPositionsEXT, which Debian 12's glslang does
// not know: shaders/position_fetch.py turns each getter below into
// OpRayQueryGetIntersectionTriangleVertexPositionsKHR (the intersection operand stays constant).
void fetchPositionsStandIn(rayQueryEXT q, bool committed, out vec3 p[3]) {
    if (committed) {
        p[0] = rayQueryGetIntersectionObjectToWorldEXT(q, true)[0];
        p[1] = rayQueryGetIntersectionObjectToWorldEXT(q, true)[1];
        p[2] = rayQueryGetIntersectionObjectToWorldEXT(q, true)[2];
    } else {
        p[0] = rayQueryGetIntersectionObjectToWorldEXT(q, false)[0];
        p[1] = rayQueryGetIntersectionObjectToWorldEXT(q, false)[1];
        p[2] = rayQueryGetIntersectionObjectToWorldEXT(q, false)[2];
    }
}
#endif

uint committedKind = 0u;
vec2 committedAttributes = vec2(0.0);

// A custom report primitive (shape 2, aabb_table.glsl): the intersection and any-hit shaders'
// parts for each of its reports, in order.
void issueReports(rayQueryEXT q, uint index, uint list, uint groupWord, float current) {
    uint instance = uint(rayQueryGetIntersectionInstanceIdEXT(q, false));
    uint geometry = uint(rayQueryGetIntersectionGeometryIndexEXT(q, false));
    uint primitive = uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, false));
    uint count = aabbWords[list];
#if PROBE_LOG
    appendLog(LOG_KIND_INTERSECTION, geometry, instance, primitive, count > 0u ? uintBitsToFloat(aabbWords[list + 1u]) : -1.0);
#endif
    bool anyHit = !rayQueryGetIntersectionCandidateAABBOpaqueEXT(q) && (groupWord & 2u) != 0u;
    float tmin = rayQueryGetRayTMinEXT(q);
    for (uint i = 0u; i < count; ++i) {
        uint w = list + 1u + 3u * i;
        float t = uintBitsToFloat(aabbWords[w]);
        uint code = aabbWords[w + 2u];
        if (!(t >= tmin && t <= current)) continue;  // outside the interval: not a hit
        uint action = 0u;
        if (anyHit) {
            atomicAdd(hits[index].anyHitInvocations, 1u);
            hits[index].lastAnyHitPrimitive = primitive;
#if PROBE_LOG
            appendLog(LOG_KIND_ANY_HIT, geometry, instance, primitive, t);
#endif
            action = code != 0u ? code - 1u : groupWord >> 8;
            if (action == 3u) action = (primitive & 1u) == 0u ? 1u : 0u;
        }
        if (action == 1u) continue;  // ignored
        rayQueryGenerateIntersectionEXT(q, t);
        committedKind = aabbWords[w + 1u];
        committedAttributes = vec2(float(i), float(8u + code));
        current = t;
        if (action == 2u) {
            rayQueryTerminateEXT(q);
            return;
        }
        if ((trace.rayFlags & gl_RayFlagsTerminateOnFirstHitEXT) != 0u) return;
    }
}

// Traces ray `index` of the batch through the query and writes its records.
void rayQueryProbe(uint index) {
    if (index >= trace.rayCount) return;
    Ray ray = rays[index];
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, trace.rayFlags, trace.cullMask, ray.originTmin.xyz, ray.originTmin.w,
                          ray.directionTmax.xyz, ray.directionTmax.w);
    while (rayQueryProceedEXT(q)) {
        uint instance = uint(rayQueryGetIntersectionInstanceIdEXT(q, false));
        uint geometry = uint(rayQueryGetIntersectionGeometryIndexEXT(q, false));
        uint primitive = uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, false));
        uint group = hitGroupOf(q, false);
        uint groupWord = group < trace.hitGroupCount ? hitGroupWords[group] : 0u;
        if (rayQueryGetIntersectionTypeEXT(q, false) == gl_RayQueryCandidateIntersectionTriangleEXT) {
            // Only non-opaque triangles reach here: the any-hit shader's part.
            if ((groupWord & 2u) == 0u) {
                rayQueryConfirmIntersectionEXT(q);
                continue;
            }
            atomicAdd(hits[index].anyHitInvocations, 1u);
            hits[index].lastAnyHitPrimitive = primitive;
#if PROBE_LOG
            appendLog(LOG_KIND_ANY_HIT, geometry, instance, primitive, rayQueryGetIntersectionTEXT(q, false));
#endif
#if PROBE_POSITIONS
            vec3 candidatePositions[3];
            fetchPositionsStandIn(q, false, candidatePositions);
            putPositions(index, POSITION_SLOT_CANDIDATE, instance, geometry, primitive, candidatePositions);
#endif
            uint action = groupWord >> 8;
            if (action == 1u || (action == 3u && (primitive & 1u) == 0u)) continue;
            rayQueryConfirmIntersectionEXT(q);
            if (action == 2u) rayQueryTerminateEXT(q);
        } else {
            // The intersection shader's part, then any-hit's for a non-opaque AABB.
            atomicAdd(hits[index].intersectionInvocations, 1u);
            float committedT = rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT
                                   ? ray.directionTmax.w
                                   : rayQueryGetIntersectionTEXT(q, true);
            if (tableShape(instance, geometry) == SHAPE_REPORTS) {
                issueReports(q, index, tableReportList(instance, geometry, primitive), groupWord, committedT);
                continue;
            }
            TableBox box = tableBox(instance, geometry, primitive);
            ProceduralHit h = intersectProcedural(box.shape, box.lo, box.hi,
                                                  rayQueryGetIntersectionObjectRayOriginEXT(q, false),
                                                  rayQueryGetIntersectionObjectRayDirectionEXT(q, false),
                                                  rayQueryGetRayTMinEXT(q), committedT);
#if PROBE_LOG
            appendLog(LOG_KIND_INTERSECTION, geometry, instance, primitive, h.found ? h.t : -1.0);
#endif
            if (!h.found) continue;
            bool opaque = rayQueryGetIntersectionCandidateAABBOpaqueEXT(q);
            if (!opaque && (groupWord & 2u) != 0u) {
                atomicAdd(hits[index].anyHitInvocations, 1u);
                hits[index].lastAnyHitPrimitive = primitive;
#if PROBE_LOG
                appendLog(LOG_KIND_ANY_HIT, geometry, instance, primitive, h.t);
#endif
                uint action = groupWord >> 8;
                if (action == 1u || (action == 3u && (primitive & 1u) == 0u)) continue;
                rayQueryGenerateIntersectionEXT(q, h.t);
                committedKind = h.kind;
                committedAttributes = h.attributes;
                if (action == 2u) rayQueryTerminateEXT(q);
            } else {
                rayQueryGenerateIntersectionEXT(q, h.t);
                committedKind = h.kind;
                committedAttributes = h.attributes;
            }
        }
    }
    uint type = rayQueryGetIntersectionTypeEXT(q, true);
    if (type == gl_RayQueryCommittedIntersectionNoneEXT) {
        atomicAdd(hits[index].missInvocations, 1u);
        hits[index].outcome = OUTCOME_MISS;
        hits[index].missShader = trace.missIndex & 0xFFFFu;
        return;
    }
    uint group = hitGroupOf(q, true);
    uint groupWord = group < trace.hitGroupCount ? hitGroupWords[group] : 0u;
    if ((trace.rayFlags & gl_RayFlagsSkipClosestHitShaderEXT) != 0u || (groupWord & 1u) == 0u) return;
    atomicAdd(hits[index].closestHitInvocations, 1u);
    hits[index].outcome = OUTCOME_CLOSEST_HIT;
    hits[index].t = rayQueryGetIntersectionTEXT(q, true);
    hits[index].primitiveId = uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, true));
    hits[index].instanceId = uint(rayQueryGetIntersectionInstanceIdEXT(q, true));
    hits[index].customIndex = uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, true));
    hits[index].geometryIndex = uint(rayQueryGetIntersectionGeometryIndexEXT(q, true));
    hits[index].hitGroup = group;
    if (type == gl_RayQueryCommittedIntersectionTriangleEXT) {
        hits[index].hitKind = rayQueryGetIntersectionFrontFaceEXT(q, true) ? 0xFEu : 0xFFu;
        vec2 bary = rayQueryGetIntersectionBarycentricsEXT(q, true);
        hits[index].bary0 = bary.x;
        hits[index].bary1 = bary.y;
#if PROBE_POSITIONS
        vec3 committedPositions[3];
        fetchPositionsStandIn(q, true, committedPositions);
        putPositions(index, POSITION_SLOT_COMMITTED, hits[index].instanceId, hits[index].geometryIndex,
                     hits[index].primitiveId, committedPositions);
#endif
    } else {
        hits[index].hitKind = committedKind;
        hits[index].bary0 = committedAttributes.x;
        hits[index].bary1 = committedAttributes.y;
    }
}
