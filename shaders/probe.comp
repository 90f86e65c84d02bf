#version 460
#extension GL_EXT_ray_query : require
#extension GL_GOOGLE_include_directive : require

// Ray-query probe in a compute shader: one invocation per ray (shaders/ray_query_loop.glsl).

layout(local_size_x = 64) in;

#define gl_LaunchIDEXT gl_GlobalInvocationID
#define gl_LaunchSizeEXT (gl_NumWorkGroups * gl_WorkGroupSize)
#include "ray_query_loop.glsl"

void main() { rayQueryProbe(gl_GlobalInvocationID.x); }
