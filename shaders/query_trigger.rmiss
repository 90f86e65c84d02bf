#version 460
#extension GL_EXT_ray_tracing : require

// Miss shader of the closest-hit ray-query probe's trigger ray: writes nothing (a trigger that
// misses leaves the record unwritten, which the comparator reports).

layout(location = 0) rayPayloadInEXT uint payload;

void main() {}
