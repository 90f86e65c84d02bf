// The reference's intersection of each kind of primitive with one ray in one instance (object
// space), in double: triangles (triangle.hpp, triangle.cpp), and AABBs (aabb.hpp) with their
// procedural shapes, boxes (aabb_box.cpp) and spheres (aabb_sphere.cpp). Each kind first runs the
// tests that drop a primitive (no candidate is made for it), then writes its own fields of the
// candidate; the fields common to both kinds are candidates.cpp's. The tests that run for every
// primitive a walk reaches are inline, in the kind's header, so that they are compiled into the
// leaf loop (candidates.cpp) as they were when it held them. Internal to asb_reference.
#pragma once

#include "reference/geometry.hpp"
#include "reference/reference.hpp"

namespace asb::reference {

// What the primitive tests read of one ray in one instance.
struct PrimitiveRay {
    const RayFrame* f;  // the object-space ray
    const ResolvedTolerances* tol;
    double k_eps_kappa;  // K_pos ε κ: T_pos = k_eps_kappa S + t_xform (section T)
    double t_xform;      // T_xform: what the fp32 instance transform may move the object ray by
    double o_abs;        // |o|∞ (object space)
    double pad;          // no T_pos inside the BLAS exceeds it
    double tmin, tmax0;  // the ray's interval as given (t_far shrinks apart from it)
};

}  // namespace asb::reference
