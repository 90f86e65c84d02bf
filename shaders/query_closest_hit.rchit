#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_EXT_ray_query : require
#extension GL_GOOGLE_include_directive : require

// Ray-query probe in a closest-hit shader: query_trigger.rgen traces one ray per launch index
// at a single opaque triangle (the trigger structure, binding 7); its closest-hit traces the
// launch index's ray of the batch through a query (shaders/ray_query_loop.glsl) against the
// case's TLAS.

#include "ray_query_loop.glsl"

layout(location = 0) rayPayloadInEXT uint payload;

void main() { rayQueryProbe(rayIndex()); }
