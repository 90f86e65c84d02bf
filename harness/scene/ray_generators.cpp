#include <algorithm>
#include <cmath>

#include "scene/generators.hpp"
#include "scene/numeric.hpp"
#include "scene/random.hpp"

namespace asb::scene {
namespace {

using Double3 = std::array<double, 3>;

Double3 add(const Double3& a, const Double3& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Double3 sub(const Double3& a, const Double3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Double3 scale(const Double3& a, double s) {
    return {a[0] * s, a[1] * s, a[2] * s};
}
double dot(const Double3& a, const Double3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Double3 cross(const Double3& a, const Double3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Double3 normalise(const Double3& a) {
    const double length = std::sqrt(dot(a, a));
    return length > 0 ? scale(a, 1.0 / length) : Double3{0, 0, 0};
}
Double3 to_double(const Vec3& v) {
    return {v[0], v[1], v[2]};
}
bool finite(const Vec3& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

Ray make_ray(const Double3& origin, const Double3& direction, const RayContext& context) {
    Ray ray{};
    for (int axis = 0; axis < 3; ++axis) {
        ray.origin[axis] = static_cast<float>(origin[axis]);
        ray.direction[axis] = static_cast<float>(direction[axis]);
    }
    ray.tmin = context.tmin;
    ray.tmax = context.tmax;
    return ray;
}

uint32_t checked_count(uint64_t count, const GeneratorParams& params, std::string_view what) {
    if (count == 0 || count > 0xFFFFFFFFull)
        throw SceneError{params.pointer(),
                         "generator gives " + std::to_string(count) + " " + std::string(what) +
                             " rays; a launch needs 1 to 2^32-1",
                         {}};
    return static_cast<uint32_t>(count);
}

GeneratedRays make_camera(const GeneratorParams& params, const RayContext& context) {
    const auto width = static_cast<uint32_t>(params.integer("width"));
    const auto height = static_cast<uint32_t>(params.integer("height"));
    const double half_fov = 0.5 * degrees_to_radians(params.real("fov_degrees"));
    const SinCos half_fov_sc = sin_cos(half_fov);
    const double tan_half = half_fov_sc.sin / half_fov_sc.cos;
    const double aspect = static_cast<double>(width) / static_cast<double>(height);
    const Double3 centre = context.world_bounds.centre();
    const double radius = std::max(context.world_bounds.radius(), 1e-6);
    double distance = params.real("distance");
    if (distance == 0) {
        // Fit the bounding sphere into the narrower of the two fields of view.
        const double narrow_tan = std::min(tan_half, tan_half * aspect);
        distance = radius * std::sqrt(1 + narrow_tan * narrow_tan) / narrow_tan;
    }
    const SinCos azimuth = sin_cos(degrees_to_radians(params.real("azimuth_degrees")));
    const SinCos elevation = sin_cos(degrees_to_radians(params.real("elevation_degrees")));
    const Double3 eye = add(
        centre, scale({elevation.cos * azimuth.sin, elevation.sin, elevation.cos * azimuth.cos}, distance));
    const Double3 forward = normalise(sub(centre, eye));
    const Double3 right = normalise(cross(forward, {0, 1, 0}));
    const Double3 up = cross(right, forward);

    GeneratedRays result;
    result.width = width;
    result.height = height;
    result.rays.resize(static_cast<size_t>(width) * height);
    const Ray prototype = make_ray(eye, {0, 0, -1}, context);
    std::vector<Double3> column_offset(width);
    for (uint32_t x = 0; x < width; ++x) {
        const double u = ((static_cast<double>(x) + 0.5) / width * 2.0 - 1.0) * tan_half * aspect;
        column_offset[x] = scale(right, u);
    }
    for (uint32_t y = 0; y < height; ++y) {
        const double v = (1.0 - (static_cast<double>(y) + 0.5) / height * 2.0) * tan_half;
        const Double3 row_direction = add(forward, scale(up, v));
        Ray* out = &result.rays[static_cast<size_t>(y) * width];
        for (uint32_t x = 0; x < width; ++x) {
            const Double3 d = add(row_direction, column_offset[x]);
            const double inverse_length = 1.0 / std::sqrt(dot(d, d));
            Ray& ray = out[x];
            ray = prototype;
            for (int axis = 0; axis < 3; ++axis)
                ray.direction[axis] = static_cast<float>(d[axis] * inverse_length);
        }
    }
    return result;
}

GeneratedRays make_ortho_grid(const GeneratorParams& params, const RayContext& context) {
    const auto width = static_cast<uint32_t>(params.integer("width"));
    const auto height = static_cast<uint32_t>(params.integer("height"));
    const Double3 centre = context.world_bounds.centre();
    const Double3 extent = context.world_bounds.extent();
    double side = params.real("size");
    if (side == 0) side = std::max(extent[0], extent[1]);
    if (side == 0) side = 2;
    double z = params.real("z");
    if (z == 0) z = context.world_bounds.max[2] + std::max(1.0, context.world_bounds.radius());
    GeneratedRays result;
    result.width = width;
    result.height = height;
    result.rays.reserve(static_cast<size_t>(width) * height);
    // Pixel centres over the square, row 0 at the smallest y.
    for (uint32_t y = 0; y < height; ++y) {
        const double py = centre[1] + ((static_cast<double>(y) + 0.5) / height - 0.5) * side;
        for (uint32_t x = 0; x < width; ++x) {
            const double px = centre[0] + ((static_cast<double>(x) + 0.5) / width - 0.5) * side;
            result.rays.push_back(make_ray({px, py, z}, {0, 0, -1}, context));
        }
    }
    return result;
}

GeneratedRays make_random(const GeneratorParams& params, const RayContext& context) {
    const uint32_t count = checked_count(params.integer("count"), params, "random");
    const Double3 centre = context.world_bounds.centre();
    double half = params.real("extent");
    if (half == 0) {
        const Double3 extent = context.world_bounds.extent();
        half = std::max({extent[0], extent[1], extent[2]});  // twice the half-size of the bounds
        if (half == 0) half = 2;
    }
    Random random(params.seed());
    GeneratedRays result;
    result.width = count;
    result.rays.reserve(count);
    for (uint32_t n = 0; n < count; ++n) {
        const Double3 origin{centre[0] + random.uniform(-half, half), centre[1] + random.uniform(-half, half),
                             centre[2] + random.uniform(-half, half)};
        Double3 direction;
        double length2;
        do {  // uniform on the sphere by rejection from the cube
            direction = {random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)};
            length2 = dot(direction, direction);
        } while (length2 > 1.0 || length2 < 1e-6);
        result.rays.push_back(make_ray(origin, scale(direction, 1.0 / std::sqrt(length2)), context));
    }
    return result;
}

// A point aimed at, with the outward normal it is approached along (object space), the side of
// the surface the ray comes from, its tilt from the normal and its azimuth about it, and whether
// the point is exactly on the feature (an edge point may be the nearest fp32 point instead).
struct Target {
    Double3 point;
    Double3 normal;
    bool exact = true;
    double side = 1;            // -1: from behind the surface
    double tilt_radians = -1;   // < 0: the generator's angle_degrees toward the fixed tangent
    double azimuth_radians = 0;
};

Double3 face_normal(const Mesh& mesh, size_t triangle) {
    const Double3 a = to_double(mesh.positions[mesh.indices[3 * triangle]]);
    const Double3 b = to_double(mesh.positions[mesh.indices[3 * triangle + 1]]);
    const Double3 c = to_double(mesh.positions[mesh.indices[3 * triangle + 2]]);
    return cross(sub(b, a), sub(c, a));  // area-weighted
}

Double3 usable_normal(const Double3& preferred, const Double3& fallback) {
    Double3 n = normalise(preferred);
    if (dot(n, n) == 0) n = normalise(fallback);
    if (dot(n, n) == 0) n = {0, 0, 1};
    return n;
}

bool triangle_finite(const Mesh& mesh, size_t triangle) {
    for (int k = 0; k < 3; ++k)
        if (!finite(mesh.positions[mesh.indices[3 * triangle + k]])) return false;
    return true;
}

// a + b, and whether that sum is exact (Knuth's TwoSum error term is zero).
bool exact_sum(double a, double b, double& sum) {
    sum = a + b;
    const double b_virtual = sum - a;
    const double a_virtual = sum - b_virtual;
    return (a - a_virtual) + (b - b_virtual) == 0;
}

// Dyadic fractions k / 2^j (k odd, j <= 8) in (0, 1), closest to 1/2 first.
std::vector<double> segment_fractions() {
    std::vector<double> fractions;
    for (int level = 1; level <= 8; ++level)
        for (int numerator = 1; numerator < (1 << level); numerator += 2)
            fractions.push_back(static_cast<double>(numerator) / (1 << level));
    std::stable_sort(fractions.begin(), fractions.end(),
                     [](double x, double y) { return std::fabs(x - 0.5) < std::fabs(y - 0.5); });
    return fractions;
}

// A point strictly inside segment [a, b] that is exactly an fp32 point: a + s (b - a) for the
// first fraction s whose every step is exact in double and whose result is an fp32 value.
std::optional<Double3> exact_point_on_segment(const Vec3& a, const Vec3& b,
                                              const std::vector<double>& fractions) {
    for (const double s : fractions) {
        Double3 point{};
        bool exact = true;
        for (int axis = 0; axis < 3 && exact; ++axis) {
            double difference = 0;
            exact = exact_sum(b[axis], -static_cast<double>(a[axis]), difference);
            const double step = difference * s;
            exact = exact && std::fma(difference, s, -step) == 0;
            exact = exact && exact_sum(a[axis], step, point[axis]);
            exact = exact && static_cast<double>(static_cast<float>(point[axis])) == point[axis];
        }
        if (exact) return point;
    }
    return std::nullopt;
}

// Whether x * y == z * w exactly: the TwoProduct pair (rounded product, exact error) is a
// function of the exact product, so equal products have equal pairs.
bool equal_products(double x, double y, double z, double w) {
    const double p = x * y, q = z * w;
    return p == q && std::fma(x, y, -p) == std::fma(z, w, -q);
}

// Whether the fp32 point p lies exactly on the open segment (a, b): p - a is parallel to b - a
// (every cross term equal, in exact arithmetic) and strictly between the ends.
bool on_open_segment(const Double3& p, const Vec3& a, const Vec3& b) {
    double pa[3], ba[3];
    for (int axis = 0; axis < 3; ++axis)
        if (!exact_sum(p[axis], -static_cast<double>(a[axis]), pa[axis]) ||
            !exact_sum(b[axis], -static_cast<double>(a[axis]), ba[axis]))
            return false;
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (!equal_products(pa[i], ba[j], pa[j], ba[i])) return false;
    bool inside = false;
    for (int axis = 0; axis < 3; ++axis) {
        if (ba[axis] == 0) continue;
        const double s = pa[axis] / ba[axis];  // parallel: the same s on every moving axis
        inside = s > 0 && s < 1;
        break;
    }
    return inside;
}

// a + s (b - a) in double, each coordinate rounded to the nearest fp32 value.
Double3 nearest_fp32_point(const Vec3& a, const Vec3& b, double s) {
    Double3 p{};
    for (int axis = 0; axis < 3; ++axis)
        p[axis] = static_cast<float>(a[axis] + s * (static_cast<double>(b[axis]) - a[axis]));
    return p;
}

// How the aimed generators spread rays over a feature (docs: cases/README.md, "at_edges").
struct Sampling {
    uint32_t points = 1;       // distinct seeded points (edges) or directions (vertices) per feature
    bool both_sides = false;   // alternate rays come from behind the surface
    double angle = 0;          // radians from the normal
    double angle_max = 0;      // > angle: seeded in [angle, angle_max] with a seeded azimuth
    bool angle_range() const { return angle_max > angle; }
};

// Point k of a feature: its side, and with an angle range a seeded tilt and azimuth.
void sample_direction(Target& target, uint32_t k, size_t feature, const Sampling& sampling, Random& random) {
    target.side = sampling.both_sides && (k + feature) % 2 == 1 ? -1.0 : 1.0;
    if (sampling.angle_range()) {
        target.tilt_radians = random.uniform(sampling.angle, sampling.angle_max);
        target.azimuth_radians = random.uniform(0, 2 * pi);
    } else if (k > 0 && sampling.angle > 0) {
        target.tilt_radians = sampling.angle;
        target.azimuth_radians = random.uniform(0, 2 * pi);
    }
}

std::vector<Target> edge_targets(const Mesh& mesh, const Sampling& sampling, Random& random) {
    // (edge key, triangle) sorted by key: each distinct index pair once, with its triangles.
    const size_t triangles = mesh.triangle_count();
    std::vector<std::pair<uint64_t, uint32_t>> edges;
    edges.reserve(triangles * 3);
    for (size_t t = 0; t < triangles; ++t) {
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = mesh.indices[3 * t + k];
            const uint32_t b = mesh.indices[3 * t + (k + 1) % 3];
            if (a == b) continue;
            edges.push_back(
                {(static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b), static_cast<uint32_t>(t)});
        }
    }
    std::sort(edges.begin(), edges.end());
    const std::vector<double> fractions = segment_fractions();
    std::vector<Target> targets;
    size_t feature = 0;
    for (size_t first = 0; first < edges.size();) {
        size_t last = first;
        Double3 normal_sum{0, 0, 0};
        Double3 first_normal{0, 0, 0};
        while (last < edges.size() && edges[last].first == edges[first].first) {
            const Double3 n = normalise(face_normal(mesh, edges[last].second));
            if (last == first) first_normal = n;
            normal_sum = add(normal_sum, n);
            ++last;
        }
        const Vec3& a = mesh.positions[edges[first].first >> 32];
        const Vec3& b = mesh.positions[edges[first].first & 0xFFFFFFFFu];
        first = last;
        if (!finite(a) || !finite(b) || (a[0] == b[0] && a[1] == b[1] && a[2] == b[2])) continue;
        const Double3 normal = usable_normal(normal_sum, first_normal);
        for (uint32_t k = 0; k < sampling.points; ++k) {
            Target target{{}, normal};
            if (k == 0) {  // the exact point closest to the midpoint, else the midpoint's nearest
                const auto exact = exact_point_on_segment(a, b, fractions);
                target.point = exact ? *exact : nearest_fp32_point(a, b, 0.5);
            } else {
                target.point = nearest_fp32_point(a, b, random.uniform(0.001, 0.999));
            }
            target.exact = on_open_segment(target.point, a, b);
            sample_direction(target, k, feature, sampling, random);
            targets.push_back(target);
        }
        ++feature;
    }
    return targets;
}

std::vector<Target> vertex_targets(const Mesh& mesh, const Sampling& sampling, Random& random) {
    std::vector<Double3> normal_sum(mesh.positions.size(), Double3{0, 0, 0});
    std::vector<bool> referenced(mesh.positions.size(), false);
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Double3 n = face_normal(mesh, t);
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.indices[3 * t + k];
            referenced[v] = true;
            normal_sum[v] = add(normal_sum[v], n);
        }
    }
    std::vector<Target> targets;
    size_t feature = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        if (!referenced[v] || !finite(mesh.positions[v])) continue;
        for (uint32_t k = 0; k < sampling.points; ++k) {
            Target target{to_double(mesh.positions[v]), usable_normal(normal_sum[v], {0, 0, 1})};
            sample_direction(target, k, feature, sampling, random);
            targets.push_back(target);
        }
        ++feature;
    }
    return targets;
}

std::vector<Target> primitive_targets(const RayContext& context) {
    std::vector<Target> targets;
    if (context.target_aabbs != nullptr) {
        for (const auto& box : *context.target_aabbs) {
            const auto& m = box.min_max;
            targets.push_back(
                {{0.5 * (static_cast<double>(m[0]) + m[3]), 0.5 * (static_cast<double>(m[1]) + m[4]),
                  0.5 * (static_cast<double>(m[2]) + m[5])},
                 {0, 0, 1}});
        }
        return targets;
    }
    const Mesh& mesh = *context.target_mesh;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        Double3 sum{0, 0, 0};
        int finite_vertices = 0;
        for (int k = 0; k < 3; ++k) {
            const Vec3& p = mesh.positions[mesh.indices[3 * t + k]];
            if (!finite(p)) continue;
            sum = add(sum, to_double(p));
            ++finite_vertices;
        }
        if (finite_vertices == 0) continue;
        const Double3 normal = triangle_finite(mesh, t) ? face_normal(mesh, t) : Double3{0, 0, 1};
        targets.push_back({scale(sum, 1.0 / finite_vertices), usable_normal(normal, {0, 0, 1})});
    }
    return targets;
}

Sampling sampling_of(const model::GeneratorCall& call, const GeneratorParams& params) {
    Sampling sampling;
    sampling.angle = degrees_to_radians(params.real("angle_degrees"));
    if (call.kind == "at_primitives") return sampling;
    sampling.points = static_cast<uint32_t>(params.integer("points"));
    sampling.both_sides = params.integer("both_sides") != 0;
    const double angle_max = params.real("angle_max_degrees");
    if (angle_max != 0 && angle_max < params.real("angle_degrees"))
        throw SceneError{params.pointer_to("angle_max_degrees"),
                         "angle_max_degrees must be 0 (one angle) or at least angle_degrees", {}};
    sampling.angle_max = degrees_to_radians(angle_max);
    const uint32_t distinct = (sampling.both_sides ? 2u : 1u);
    if (call.kind == "at_vertices" && sampling.points > distinct && !sampling.angle_range() && sampling.angle == 0)
        throw SceneError{params.pointer_to("points"),
                         "at_vertices gives " + std::to_string(sampling.points) +
                             " rays per vertex only with directions to tell them apart: set angle_degrees or "
                             "angle_max_degrees (or both_sides for 2)",
                         {}};
    return sampling;
}

GeneratedRays make_aimed(const model::GeneratorCall& call, const GeneratorParams& params,
                         const RayContext& context) {
    if (context.target_mesh == nullptr && context.target_aabbs == nullptr)
        throw SceneError{
            params.pointer() + "/geometry", "ray generator '" + call.kind + "' needs a target geometry", {}};
    const Sampling sampling = sampling_of(call, params);
    Random random(params.seed());
    std::vector<Target> targets;
    if (call.kind == "at_primitives") {
        targets = primitive_targets(context);
    } else {
        if (context.target_mesh == nullptr)
            throw SceneError{params.pointer() + "/geometry",
                             "ray generator '" + call.kind + "' needs triangle geometry as its target",
                             {}};
        targets = call.kind == "at_edges" ? edge_targets(*context.target_mesh, sampling, random)
                                          : vertex_targets(*context.target_mesh, sampling, random);
    }
    if (targets.empty())
        throw SceneError{params.pointer(),
                         "ray generator '" + call.kind + "' found nothing to aim at in its geometry",
                         {}};
    const uint64_t requested = params.integer("count");
    const uint32_t count = checked_count(requested == 0 ? targets.size() : requested, params, call.kind);
    const double distance = params.real("distance");
    const SinCos tilt = sin_cos(sampling.angle);
    const double offset = params.real("offset");

    auto to_world = [&](const Double3& p) {
        Double3 q = p;
        if (context.geometry_transform) q = transform_point(*context.geometry_transform, q);
        q = transform_point(context.instance_transform, q);
        return Double3{q[0] + offset, q[1] + offset, q[2] + offset};
    };
    GeneratedRays result;
    result.width = count;
    result.rays.reserve(count);
    for (uint32_t n = 0; n < count; ++n) {
        // More rays than targets: cycle; fewer: spread evenly over them.
        const size_t index = count >= targets.size()
                                 ? n % targets.size()
                                 : static_cast<size_t>(uint64_t{n} * targets.size() / count);
        const Target& target = targets[index];
        const Double3 normal = scale(target.normal, target.side);
        const Double3 helper = std::fabs(normal[0]) < 0.9 ? Double3{1, 0, 0} : Double3{0, 1, 0};
        const Double3 tangent = normalise(cross(normal, helper));
        Double3 away = add(scale(normal, tilt.cos), scale(tangent, tilt.sin));
        if (target.tilt_radians >= 0) {
            const SinCos t = sin_cos(target.tilt_radians), a = sin_cos(target.azimuth_radians);
            const Double3 around = add(scale(tangent, a.cos), scale(cross(normal, tangent), a.sin));
            away = add(scale(normal, t.cos), scale(around, t.sin));
        }
        const Double3 point_world = to_world(target.point);
        const Double3 origin_world = to_world(add(target.point, scale(away, distance)));
        Ray ray = make_ray(origin_world, {0, 0, -1}, context);
        // Direction from the fp32 origin to the fp32 target, so t = 1 at the target.
        for (int axis = 0; axis < 3; ++axis)
            ray.direction[axis] = static_cast<float>(
                static_cast<double>(static_cast<float>(point_world[axis])) - ray.origin[axis]);
        result.rays.push_back(ray);
        if (!target.exact) ++result.inexact_targets;
    }
    return result;
}

}  // namespace

GeneratedRays generate_rays(const model::GeneratorCall& call, const RayContext& context,
                            const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::rays, pointer);
    if (call.kind == "camera") return make_camera(params, context);
    if (call.kind == "ortho_grid") return make_ortho_grid(params, context);
    if (call.kind == "random") return make_random(params, context);
    if (call.kind == "at_primitives" || call.kind == "at_edges" || call.kind == "at_vertices")
        return make_aimed(call, params, context);
    throw SceneError{pointer + "/kind", "ray generator '" + call.kind + "' is not implemented", {}};
}

}  // namespace asb::scene
