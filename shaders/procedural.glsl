// The procedural shapes inside AABBs, computed in fp32 in object space exactly as
// harness/reference/reference.hpp documents them (the reference computes the same in
// double; the comparator allows the fp32 rounding). Shared by the intersection probe and
// the ray-query probe.
//   box (shape 0): t = max(t_enter, tmin), reported when t <= min(t_exit, tmax); hit kind
//       2 * enter_axis + (d < 0 ? 1 : 0), or 6 when the ray starts inside; attributes: the
//       hit point's box-relative coordinates on the other two axes.
//   sphere (shape 1): centre = box centre, radius = half the smallest extent; the nearer root
//       in [tmin, tmax] (hit kind 0), else the farther one (hit kind 1); attributes: the unit
//       normal's x and y.
struct ProceduralHit {
    bool found;
    float t;
    uint kind;
    vec2 attributes;
};

ProceduralHit intersectProcedural(uint shape, vec3 lo, vec3 hi, vec3 o, vec3 d, float tmin, float tmax) {
    bool found = false;
    float t = 0.0;
    uint kind = 0u;
    vec2 attr = vec2(0.0);
    if (shape == 0u) {
        float tEnter = -1.0 / 0.0;
        float tExit = 1.0 / 0.0;
        int enterAxis = 0;
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0.0) {
                if (o[a] < lo[a] || o[a] > hi[a]) outside = true;
            } else {
                float t0 = (lo[a] - o[a]) / d[a];
                float t1 = (hi[a] - o[a]) / d[a];
                float near = min(t0, t1);
                if (near > tEnter) {
                    tEnter = near;
                    enterAxis = a;
                }
                tExit = min(tExit, max(t0, t1));
            }
        }
        if (!outside) {
            t = max(tEnter, tmin);
            found = t <= min(tExit, tmax);
            vec3 p = o + t * d;
            vec3 extent = hi - lo;
            vec3 q = vec3(extent.x > 0.0 ? (p.x - lo.x) / extent.x : 0.0, extent.y > 0.0 ? (p.y - lo.y) / extent.y : 0.0,
                          extent.z > 0.0 ? (p.z - lo.z) / extent.z : 0.0);
            if (tEnter >= tmin) {
                kind = uint(2 * enterAxis + (d[enterAxis] < 0.0 ? 1 : 0));
                attr = vec2(q[(enterAxis + 1) % 3], q[(enterAxis + 2) % 3]);
            } else {
                kind = 6u;
                attr = q.xy;
            }
        }
    } else {
        vec3 centre = 0.5 * (lo + hi);
        vec3 extent = hi - lo;
        float radius = 0.5 * min(extent.x, min(extent.y, extent.z));
        vec3 oc = o - centre;
        float a = dot(d, d);
        float b = dot(oc, d);
        float k = dot(oc, oc) - radius * radius;
        float disc = b * b - a * k;
        if (disc >= 0.0) {
            float s = sqrt(disc);
            float t0 = (-b - s) / a;
            float t1 = (-b + s) / a;
            if (t0 >= tmin && t0 <= tmax) {
                t = t0;
                kind = 0u;
                found = true;
            } else if (t1 >= tmin && t1 <= tmax) {
                t = t1;
                kind = 1u;
                found = true;
            }
            vec3 n = (o + t * d - centre) / radius;
            attr = n.xy;
        }
    }
    ProceduralHit hit;
    hit.found = found;
    hit.t = t;
    hit.kind = kind;
    hit.attributes = attr;
    return hit;
}
