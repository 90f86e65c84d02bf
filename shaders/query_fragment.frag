#version 460
#extension GL_EXT_ray_query : require
#extension GL_GOOGLE_include_directive : require

// Ray-query probe in a fragment shader: one query per pixel of a full-screen triangle over a
// viewport trace.launchWidth pixels wide; pixel (x, y) traces ray x + y * launchWidth
// (shaders/ray_query_loop.glsl). No colour output. Needs fragmentStoresAndAtomics.

#define gl_LaunchIDEXT uvec3(uint(gl_FragCoord.x), uint(gl_FragCoord.y), 0u)
#define gl_LaunchSizeEXT uvec3(trace.launchWidth, 1u, 1u)
#include "ray_query_loop.glsl"

void main() { rayQueryProbe(rayIndex()); }
