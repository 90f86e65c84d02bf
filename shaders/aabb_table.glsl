// The AABB table the harness builds from the scene (harness/probes/tracer.cpp,
// aabb_table_words): aabbWords[instance] is the base of that instance's geometry table; at
// base + 2 g: the first word of geometry g's boxes (6 floats each, in primitive order) and
// its shape (0 box, 1 sphere, 2 reports). For shape 2 that first word is instead a directory:
// one word per primitive, where its report list starts: the count, then per report its t (float
// bits), hit kind and after-any-hit code (0: the hit group's action, 1 accept, 2 ignore,
// 3 terminate).
layout(std430, set = 0, binding = 5) readonly buffer AabbTable { uint aabbWords[]; };

struct TableBox {
    uint shape;
    vec3 lo;
    vec3 hi;
};

#define SHAPE_REPORTS 2u

uint tableShape(uint instance, uint geometry) {
    return aabbWords[aabbWords[instance] + 2u * geometry + 1u];
}

// The word where a reports primitive's list starts (shape 2 only).
uint tableReportList(uint instance, uint geometry, uint primitive) {
    return aabbWords[aabbWords[aabbWords[instance] + 2u * geometry] + primitive];
}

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
