#version 460
#extension GL_EXT_ray_query : require
#extension GL_GOOGLE_include_directive : require

// Ray-query probe in a vertex shader: a point-list draw of one vertex per ray, rasterization
// discarded; vertex i traces ray i (shaders/ray_query_loop.glsl). Needs
// vertexPipelineStoresAndAtomics. The specification runs a vertex shader at least once per vertex
// and leaves how many times to the implementation, stores and atomics included (Vertex Shader
// Execution): a driver that ran a vertex twice would show doubled invocation counts here, which the
// comparator reports. Lavapipe runs each vertex once.

#define gl_LaunchIDEXT uvec3(uint(gl_VertexIndex), 0u, 0u)
#define gl_LaunchSizeEXT uvec3(trace.rayCount, 1u, 1u)
#include "ray_query_loop.glsl"

void main() {
    rayQueryProbe(uint(gl_VertexIndex));
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
    gl_PointSize = 1.0;
}
