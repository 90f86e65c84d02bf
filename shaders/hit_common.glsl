// Built-ins of the stages that see a candidate (intersection, any-hit, closest-hit), and
// the shader record every hit group carries: its index and its any-hit action.
layout(shaderRecordEXT, std430) buffer HitGroupRecord {
    uint hitGroupIndex;
    uint anyHitAction;  // 0 accept, 1 ignore, 2 terminate, 3 ignore even primitives
};

#if PROBE_BUILTINS
void putCandidateBuiltins(uint base) {
    putLaunch(base);
    putU(base, BW_PRIMITIVE_ID, uint(gl_PrimitiveID));
    putU(base, BW_INSTANCE_ID, uint(gl_InstanceID));
    putU(base, BW_CUSTOM_INDEX, uint(gl_InstanceCustomIndexEXT));
    putU(base, BW_GEOMETRY_INDEX, uint(gl_GeometryIndexEXT));
    putU(base, BW_INCOMING_FLAGS, gl_IncomingRayFlagsEXT);
#if PROBE_CULL_MASK
    putU(base, BW_CULL_MASK, gl_CullMaskEXT);
#endif
    putV3(base, BW_WORLD_ORIGIN, gl_WorldRayOriginEXT);
    putV3(base, BW_WORLD_DIRECTION, gl_WorldRayDirectionEXT);
    putV3(base, BW_OBJECT_ORIGIN, gl_ObjectRayOriginEXT);
    putV3(base, BW_OBJECT_DIRECTION, gl_ObjectRayDirectionEXT);
    putF(base, BW_TMIN, gl_RayTminEXT);
    putF(base, BW_TMAX, gl_RayTmaxEXT);
    for (uint c = 0u; c < 4u; ++c) {
        putV3(base, BW_OBJECT_TO_WORLD + 3u * c, gl_ObjectToWorldEXT[c]);
        putV3(base, BW_WORLD_TO_OBJECT + 3u * c, gl_WorldToObjectEXT[c]);
    }
    for (uint c = 0u; c < 3u; ++c) {
        vec4 o2w = gl_ObjectToWorld3x4EXT[c];
        vec4 w2o = gl_WorldToObject3x4EXT[c];
        for (uint r = 0u; r < 4u; ++r) {
            putF(base, BW_OBJECT_TO_WORLD_3X4 + 4u * c + r, o2w[r]);
            putF(base, BW_WORLD_TO_OBJECT_3X4 + 4u * c + r, w2o[r]);
        }
    }
}
#endif

#if PROBE_POSITIONS
// Stand-in for gl_HitTriangleVertexPositionsEXT, which Debian 12's glslang does not know:
// shaders/position_fetch.py makes it the HitTriangleVertexPositionsKHR Input built-in. Read only
// for triangle hits (VUID-HitTriangleVertexPositionsKHR-HitTriangleVertexPositionsKHR-08750).
vec3 hitTriangleVertexPositionsStandIn[3];
bool hitIsTriangle() { return gl_HitKindEXT == gl_HitKindFrontFacingTriangleEXT || gl_HitKindEXT == gl_HitKindBackFacingTriangleEXT; }
#endif
