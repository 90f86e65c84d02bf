// The procedural generators of generator_specs(): triangle meshes, AABBs, rays, instance
// transforms, deformations (BLAS updates) and motions (TLAS frames). Every generator is
// seeded (GeneratorCall::seed) and gives the same values on every machine. Parameters absent
// from GeneratorCall::params take the table's defaults. Errors throw SceneError naming
// `pointer` (the generator object) or `pointer + "/" + parameter`.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/case_model.hpp"
#include "model/generator_specs.hpp"
#include "scene/scene.hpp"

namespace asb::scene {

using model::Vec3;

// An indexed fp32 triangle list, as generated or loaded (before encoding).
struct Mesh {
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;  // three per triangle

    size_t triangle_count() const { return indices.size() / 3; }
};

// Axis-aligned bounds in double, over finite points only.
struct Bounds {
    std::array<double, 3> min{std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity()};
    std::array<double, 3> max{-std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()};

    bool empty() const { return !(min[0] <= max[0] && min[1] <= max[1] && min[2] <= max[2]); }
    void add(double x, double y, double z);  // ignores points with a non-finite component
    void add(const Bounds& other);
    std::array<double, 3> centre() const;
    std::array<double, 3> extent() const;  // max - min (zeros when empty)
    double radius() const;                 // half the diagonal
};

Bounds mesh_bounds(const Mesh& mesh);  // of the vertices referenced by triangles
Bounds aabb_bounds(std::span<const model::Aabb> aabbs);
// The bounds of `bounds` after an affine transform (its eight corners).
Bounds transform_bounds(const Bounds& bounds, const model::Matrix3x4& transform);

// A generator's parameters, checked against generator_specs(): the kind must exist for `use`,
// every given parameter must be one of the kind's, in range and integral where required.
class GeneratorParams {
  public:
    GeneratorParams(const model::GeneratorCall& call, model::GeneratorUse use, std::string pointer);
    double real(std::string_view name) const;
    uint64_t integer(std::string_view name) const;
    const std::string& pointer() const { return pointer_; }
    std::string pointer_to(std::string_view name) const { return pointer_ + "/" + std::string(name); }
    uint64_t seed() const { return seed_; }

  private:
    const model::GeneratorSpec* spec_;
    const model::GeneratorCall* call_;
    std::string pointer_;
    uint64_t seed_;
};

// Triangle generators. Windings are counter-clockwise seen from the outside (+z for flat
// shapes), so a ray along -z hits the front face.
//   grid: (nx+1)(ny+1) shared vertices, 2*nx*ny triangles in z = `z`; x and y on a grid of
//     2^(floor(log2 size)-22), so that edge midpoints are exact in fp32.
//   icosphere: closed, each edge shared by two triangles in opposite directions; centred at
//     (offset, offset, offset), each coordinate computed in double and rounded once to fp32.
//   soup: `count` independent triangles (no shared vertices).
//   closed_fan: vertex 0 at the origin, `valence` rim vertices, triangle k = (0, 1+k, 1+(k+1)%valence).
//   subdivided_square: starts from two triangles and repeatedly inserts a random point strictly
//     inside the largest triangle (barycentrics in [0.2, 0.5]); coordinates lie on a grid of
//     2^(floor(log2 size)-22) so that edge midpoints are exact in fp32. `triangles` rounds down to
//     an even count. `z_variation` > 0 gives inserted points a random z in [-z_variation, z_variation].
//   degenerate_mix: 8*count triangles, one per unit cell in z = 0; triangle j is valid for even
//     j, and for odd j: j%8==1 zero area (three equal positions), 3 collinear, 5 repeated index,
//     7 NaN in x of its first vertex (inactive).
Mesh generate_triangles(const model::GeneratorCall& call, const std::string& pointer);

// AABB generators: box_grid (nx*ny boxes in z = 0), box_scatter (seeded boxes in a cube).
std::vector<model::Aabb> generate_aabbs(const model::GeneratorCall& call, const std::string& pointer);

// What the scene tells the ray generators.
struct RayContext {
    Bounds world_bounds;  // of the TLAS content at frame 0 (falls back to [-1, 1]^3 when empty)
    // Aimed generators: the target geometry as the device reads it (decoded positions, final
    // triangle order) or its boxes, and the transforms from its space to world space.
    const Mesh* target_mesh = nullptr;
    const std::vector<model::Aabb>* target_aabbs = nullptr;
    std::optional<model::Matrix3x4> geometry_transform;
    model::Matrix3x4 instance_transform = model::identity_3x4;
    float tmin = 0.0f;
    float tmax = 1e30f;
};

struct GeneratedRays {
    std::vector<Ray> rays;
    uint32_t width = 0;
    uint32_t height = 1;
    // Aimed rays whose target is the nearest fp32 point to a point of an edge, not exactly on it.
    uint64_t inexact_targets = 0;
};

// camera, ortho_grid: width x height rays, row-major (index = y * width + x).
// random, at_*: width = count, height = 1.
// at_edges: per distinct edge (index pair) with finite, distinct ends, `points` targets: the
//   first the point exactly on the segment closest to its midpoint (the midpoint when exact, else
//   the nearest exact dyadic fraction k/2^j, j <= 8), else the nearest fp32 point to the midpoint;
//   the others seeded fractions in (0.001, 0.999), each coordinate rounded to the nearest fp32
//   value. A target not exactly on its edge counts in GeneratedRays::inexact_targets.
// at_vertices: per distinct referenced finite vertex, `points` rays (distinct directions).
// at_primitives: one ray per triangle (the centroid of its finite vertices) or box (its centre).
// Aimed rays start `distance` from the target, tilted `angle_degrees` from the normal, with
// direction = target - origin (so t = 1 at the target). For at_edges and at_vertices,
// `both_sides` 1 puts every other target's origin behind the surface (along the negated normal),
// and `angle_max_degrees` above `angle_degrees` seeds each target's tilt in that range and its
// azimuth about the normal (the second and later points of a feature get a seeded azimuth too).
GeneratedRays generate_rays(const model::GeneratorCall& call, const RayContext& context,
                            const std::string& pointer);

// Instance generators: one transform per instance (grid: translations on a square grid in
// y = 0; scatter: translation * rotation about +y * uniform scale).
std::vector<model::Matrix3x4> generate_instance_transforms(const model::GeneratorCall& call,
                                                           const std::string& pointer);

// Deformation of update step `step` (1 for the first update) applied in place to positions
// (wave, jitter). Non-finite vertices are left as they are.
void apply_deformation(const model::GeneratorCall& call, uint32_t step, std::span<Vec3> positions,
                       const std::string& pointer);

// Motion of TLAS frame `frame` (1 for the first frame after the build) applied in place to the
// instance transforms of the previous frame: orbit (R_y * M), jitter (random translation).
void apply_motion(const model::GeneratorCall& call, uint32_t frame, std::span<model::Matrix3x4> transforms,
                  const std::string& pointer);

// Reorders the triangles of `mesh` (vertices stay where they are): spatially_sorted by the
// Morton code of their centroids (stable), shuffled by a seeded Fisher-Yates.
void apply_order(model::PrimitiveOrder order, uint64_t order_seed, Mesh& mesh);

// a * b (apply b first), computed in double and rounded once.
model::Matrix3x4 compose(const model::Matrix3x4& a, const model::Matrix3x4& b);
std::array<double, 3> transform_point(const model::Matrix3x4& m, const std::array<double, 3>& p);

}  // namespace asb::scene
