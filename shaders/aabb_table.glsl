// The AABB table the harness builds from the scene (harness/probes/tracer.cpp,
// aabb_table_words): aabbWords[instance] is the base of that instance's geometry table; at
// base + 2 g: the first word of geometry g's boxes (6 floats each, in primitive order) and
// its shape (0 box, 1 sphere).
layout(std430, set = 0, binding = 5) readonly buffer AabbTable { uint aabbWords[]; };

struct TableBox {
    uint shape;
    vec3 lo;
    vec3 hi;
};

TableBox tableBox(uint instance, uint geometry, uint primitive) {
    uint geometryBase = aabbWords[instance] + 2u * geometry;
    uint w = aabbWords[geometryBase] + 6u * primitive;
    TableBox b;
    b.shape = aabbWords[geometryBase + 1u];
    b.lo = vec3(uintBitsToFloat(aabbWords[w]), uintBitsToFloat(aabbWords[w + 1u]), uintBitsToFloat(aabbWords[w + 2u]));
    b.hi = vec3(uintBitsToFloat(aabbWords[w + 3u]), uintBitsToFloat(aabbWords[w + 4u]),
                uintBitsToFloat(aabbWords[w + 5u]));
    return b;
}
