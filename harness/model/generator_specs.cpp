#include "model/generator_specs.hpp"

#include <array>

namespace asb::model {
namespace {

using P = ParamSpec;
constexpr double big = 1e30;

// Triangle generators.
constexpr std::array grid_params{
    P{"nx", 1, 1 << 14, 8, true, false, "cells along x"},
    P{"ny", 1, 1 << 14, 8, true, false, "cells along y"},
    P{"size", 1e-30, big, 2, false, false, "edge length of the square grid, centred at the origin in z = 0"},
    P{"z", -big, big, 0, false, false, "plane height"},
};
constexpr std::array icosphere_params{
    P{"subdivisions", 0, 9, 2, true, false, "Loop-style subdivisions of the icosahedron"},
    P{"radius", 1e-30, big, 1, false, false, "sphere radius"},
    P{"offset", -big, big, 0, false, false,
      "added to every coordinate before rounding to fp32 (a sphere centred at (offset, offset, offset))"},
};
constexpr std::array soup_params{
    P{"count", 1, 1 << 26, 1000, true, true, "number of independent triangles"},
    P{"extent", 1e-30, big, 10, false, false, "half-size of the cube the centres lie in"},
    P{"size", 1e-30, big, 0.5, false, false, "triangle edge scale"},
};
constexpr std::array fan_params{
    P{"valence", 3, 1 << 16, 8, true, true, "triangles around the shared centre vertex (a closed fan)"},
    P{"radius", 1e-30, big, 1, false, false, "distance of the rim vertices from the centre"},
};
constexpr std::array subdivided_square_params{
    P{"triangles", 2, 1 << 16, 64, true, true,
      "target triangle count, by random point insertion (no T-junctions)"},
    P{"size", 1e-30, big, 2, false, false, "edge length of the square in z = 0"},
    P{"z_variation", 0, big, 0, false, false,
      "inserted points get a seeded z in [-z_variation, z_variation] (0: flat)"},
};
constexpr std::array degenerate_params{
    P{"count", 1, 1 << 20, 16, true, false, "triangles of each degenerate kind interleaved with valid ones"},
};

// AABB generators.
constexpr std::array box_grid_params{
    P{"nx", 1, 4096, 4, true, false, "boxes along x"},
    P{"ny", 1, 4096, 4, true, false, "boxes along y"},
    P{"size", 1e-30, big, 2, false, false, "extent of the whole grid"},
    P{"fill", 0.01, 1, 0.8, false, false, "fraction of each cell a box fills"},
};
constexpr std::array box_scatter_params{
    P{"count", 1, 1 << 24, 100, true, true, "number of boxes"},
    P{"extent", 1e-30, big, 10, false, false, "half-size of the cube the boxes lie in"},
    P{"size", 1e-30, big, 0.5, false, false, "box edge length"},
};

// Ray generators.
constexpr std::array camera_params{
    P{"width", 1, 1 << 14, 64, true, false, "image width (rays along x)"},
    P{"height", 1, 1 << 14, 64, true, false, "image height"},
    P{"fov_degrees", 1e-3, 179, 60, false, false, "vertical field of view"},
    P{"distance", 0, big, 0, false, false, "camera distance from the scene centre; 0: fit the scene bounds"},
    P{"azimuth_degrees", -360, 360, 30, false, false, "camera direction around +y"},
    P{"elevation_degrees", -89, 89, 20, false, false, "camera elevation"},
};
constexpr std::array ortho_params{
    P{"width", 1, 1 << 14, 16, true, false, "rays along x"},
    P{"height", 1, 1 << 14, 16, true, false, "rays along y"},
    P{"size", 0, big, 0, false, false, "side of the square covered; 0: the scene bounds"},
    P{"z", -big, big, 0, false, false, "origin plane height; 0: above the scene bounds"},
};
constexpr std::array random_ray_params{
    P{"count", 1, 1 << 26, 1024, true, true, "number of rays"},
    P{"extent", 0, big, 0, false, false, "half-size of the origin cube; 0: twice the scene bounds"},
};
constexpr std::array aimed_params{
    P{"count", 0, 1 << 26, 0, true, false, "rays (0: one per target)"},
    P{"distance", 1e-30, big, 2, false, false, "distance of the origin from the target along the normal"},
    P{"angle_degrees", 0, 90, 0, false, false, "angle between the ray and the surface normal"},
    P{"offset", -big, big, 0, false, false,
      "extra offset added to every target coordinate (far-from-origin tests)"},
};
// at_edges and at_vertices: the aimed parameters and how rays are spread over each feature.
constexpr std::array feature_params{
    aimed_params[0], aimed_params[1], aimed_params[2], aimed_params[3],
    P{"points", 1, 4096, 1, true, false,
      "distinct targets per edge (the exact point nearest the midpoint, then seeded points, each exact "
      "where fp32 can hold it, else the nearest fp32 point) or distinct directions per vertex"},
    P{"both_sides", 0, 1, 0, true, false, "1: every other target is approached from behind the surface"},
    P{"angle_max_degrees", 0, 90, 0, false, false,
      "above angle_degrees: each target's tilt seeded in [angle_degrees, angle_max_degrees], its azimuth "
      "about the normal seeded; 0: every ray tilted by angle_degrees"},
};

// Instance generators.
constexpr std::array instance_grid_params{
    P{"count", 1, 1 << 24, 16, true, true, "number of instances, laid on a square grid in y = 0"},
    P{"spacing", 0, big, 3, false, false, "distance between neighbours"},
};
constexpr std::array scatter_params{
    P{"count", 1, 1 << 24, 1000, true, true, "number of instances"},
    P{"extent", 0, big, 100, false, false, "half-size of the square the instances lie in (y = 0)"},
    P{"min_scale", 1e-6, big, 0.8, false, false, "smallest uniform scale"},
    P{"max_scale", 1e-6, big, 1.2, false, false, "largest uniform scale"},
};

// Deformations (update steps) and motions (TLAS frames).
constexpr std::array wave_params{
    P{"amplitude", 0, big, 0.1, false, false, "displacement along the normal axis (z)"},
    P{"wavelength", 1e-30, big, 1, false, false, "spatial period"},
    P{"phase", -big, big, 0, false, false, "phase, advanced per step by the step index"},
};
constexpr std::array jitter_params{
    P{"amount", 0, big, 0.01, false, false, "largest displacement per component"},
};
constexpr std::array orbit_params{
    P{"degrees", -360, 360, 5, false, false, "rotation about +y of every instance position per frame"},
};

constexpr std::array specs{
    GeneratorSpec{GeneratorUse::triangles, "grid",
                  "a regular nx by ny grid of quads split into two triangles each", grid_params},
    GeneratorSpec{GeneratorUse::triangles, "icosphere",
                  "a subdivided icosahedron, closed and consistently wound", icosphere_params},
    GeneratorSpec{GeneratorUse::triangles, "soup", "seeded random triangles in a cube", soup_params},
    GeneratorSpec{GeneratorUse::triangles, "closed_fan",
                  "a closed fan of `valence` triangles in z = 0 around the origin", fan_params},
    GeneratorSpec{GeneratorUse::triangles, "subdivided_square",
                  "a square split by seeded random point insertion", subdivided_square_params},
    GeneratorSpec{GeneratorUse::triangles, "degenerate_mix",
                  "valid triangles interleaved with zero-area, collinear, repeated-index and NaN-x ones",
                  degenerate_params},
    GeneratorSpec{GeneratorUse::aabbs, "box_grid", "an nx by ny grid of boxes in z = 0", box_grid_params},
    GeneratorSpec{GeneratorUse::aabbs, "box_scatter", "seeded random boxes in a cube", box_scatter_params},
    GeneratorSpec{GeneratorUse::rays, "camera", "a pinhole camera looking at the scene centre",
                  camera_params},
    GeneratorSpec{GeneratorUse::rays, "ortho_grid", "a grid of parallel rays along -z over the scene",
                  ortho_params},
    GeneratorSpec{GeneratorUse::rays, "random", "seeded random origins and directions", random_ray_params},
    GeneratorSpec{GeneratorUse::rays, "at_primitives",
                  "rays aimed at the centroid of each primitive of a geometry", aimed_params},
    GeneratorSpec{GeneratorUse::rays, "at_edges",
                  "rays aimed at `points` points of each edge of a geometry (exact in fp32 where possible)",
                  feature_params},
    GeneratorSpec{GeneratorUse::rays, "at_vertices", "rays aimed at each vertex of a geometry", feature_params},
    GeneratorSpec{GeneratorUse::instances, "grid", "instances on a square grid", instance_grid_params},
    GeneratorSpec{GeneratorUse::instances, "scatter",
                  "seeded random positions, rotations about +y and scales", scatter_params},
    GeneratorSpec{GeneratorUse::deformation, "wave",
                  "z += amplitude * sin(2 pi (x + y) / wavelength + phase + step)", wave_params},
    GeneratorSpec{GeneratorUse::deformation, "jitter", "seeded random displacement of every vertex",
                  jitter_params},
    GeneratorSpec{GeneratorUse::motion, "orbit", "rotate every instance about +y", orbit_params},
    GeneratorSpec{GeneratorUse::motion, "jitter", "seeded random translation of every instance",
                  jitter_params},
};

}  // namespace

std::span<const GeneratorSpec> generator_specs() {
    return specs;
}

const GeneratorSpec* find_generator(GeneratorUse use, std::string_view kind) {
    for (const auto& s : specs)
        if (s.use == use && s.kind == kind) return &s;
    return nullptr;
}

std::string_view to_string(GeneratorUse use) {
    switch (use) {
        case GeneratorUse::triangles:
            return "triangles";
        case GeneratorUse::aabbs:
            return "aabbs";
        case GeneratorUse::rays:
            return "rays";
        case GeneratorUse::instances:
            return "instances";
        case GeneratorUse::deformation:
            return "deformation";
        case GeneratorUse::motion:
            return "motion";
    }
    return "?";
}

}  // namespace asb::model
