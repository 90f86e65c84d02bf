#include "scene/generators.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "io/text_format.hpp"
#include "scene/numeric.hpp"
#include "scene/random.hpp"

namespace asb::scene {
namespace {

using Double3 = std::array<double, 3>;

constexpr float quiet_nan = std::numeric_limits<float>::quiet_NaN();

Vec3 to_float(const Double3& v) {
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}
bool finite(const Vec3& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Parameters in messages with every digit a double has.
std::string format_number(double value) {
    return io::format_number(value, 17);
}

// ---------------------------------------------------------------------------------------------
// Triangle generators

Mesh make_grid(const GeneratorParams& params) {
    const uint64_t nx = params.integer("nx");
    const uint64_t ny = params.integer("ny");
    const double size = params.real("size");
    const float z = static_cast<float>(params.real("z"));
    // Coordinates on a power-of-two grid so that every edge midpoint is exact in fp32.
    const double step = std::ldexp(1.0, std::ilogb(size) - 22);
    auto coordinate = [&](uint64_t i, uint64_t n) {
        const double value = -0.5 * size + size * static_cast<double>(i) / static_cast<double>(n);
        return static_cast<float>(std::nearbyint(value / step) * step);
    };
    Mesh mesh;
    mesh.positions.reserve((nx + 1) * (ny + 1));
    mesh.indices.reserve(nx * ny * 6);
    std::vector<float> xs(nx + 1);
    for (uint64_t i = 0; i <= nx; ++i) xs[i] = coordinate(i, nx);
    for (uint64_t j = 0; j <= ny; ++j) {
        const float y = coordinate(j, ny);
        for (uint64_t i = 0; i <= nx; ++i) mesh.positions.push_back({xs[i], y, z});
    }
    const auto row = static_cast<uint32_t>(nx + 1);
    for (uint32_t j = 0; j < ny; ++j) {
        for (uint32_t i = 0; i < nx; ++i) {
            const uint32_t v00 = j * row + i;
            const uint32_t v10 = v00 + 1;
            const uint32_t v01 = v00 + row;
            const uint32_t v11 = v01 + 1;
            mesh.indices.insert(mesh.indices.end(), {v00, v10, v11, v00, v11, v01});
        }
    }
    return mesh;
}

Mesh make_icosphere(const GeneratorParams& params) {
    const uint64_t subdivisions = params.integer("subdivisions");
    const double radius = params.real("radius");
    const double offset = params.real("offset");
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Double3> unit = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    auto normalise = [](Double3 v) {
        const double length = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        return Double3{v[0] / length, v[1] / length, v[2] / length};
    };
    for (auto& v : unit) v = normalise(v);
    std::vector<uint32_t> indices = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                     4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                     6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
    for (uint64_t level = 0; level < subdivisions; ++level) {
        std::unordered_map<uint64_t, uint32_t> midpoints;
        midpoints.reserve(indices.size());
        std::vector<uint32_t> next;
        next.reserve(indices.size() * 4);
        unit.reserve(unit.size() + indices.size() / 2);
        auto midpoint = [&](uint32_t a, uint32_t b) {
            const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            const auto [it, inserted] = midpoints.try_emplace(key, static_cast<uint32_t>(unit.size()));
            if (inserted) {
                const Double3 pa = unit[a];
                const Double3 pb = unit[b];
                unit.push_back(normalise({pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]}));
            }
            return it->second;
        };
        for (size_t k = 0; k < indices.size(); k += 3) {
            const uint32_t a = indices[k], b = indices[k + 1], c = indices[k + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        indices.swap(next);
    }
    Mesh mesh;
    mesh.positions.reserve(unit.size());
    for (const auto& v : unit)
        mesh.positions.push_back(
            to_float({v[0] * radius + offset, v[1] * radius + offset, v[2] * radius + offset}));
    mesh.indices = std::move(indices);
    return mesh;
}

Mesh make_soup(const GeneratorParams& params) {
    const uint64_t count = params.integer("count");
    const double extent = params.real("extent");
    const double size = params.real("size");
    Random random(params.seed());
    Mesh mesh;
    mesh.positions.reserve(count * 3);
    mesh.indices.resize(count * 3);
    std::iota(mesh.indices.begin(), mesh.indices.end(), 0u);
    for (uint64_t n = 0; n < count; ++n) {
        const Double3 centre{random.uniform(-extent, extent), random.uniform(-extent, extent),
                             random.uniform(-extent, extent)};
        std::array<Double3, 3> corner{};
        // Redraw slivers: the cross product of the edges must reach a tenth of size^2.
        for (int attempt = 0; attempt < 64; ++attempt) {
            for (auto& c : corner)
                for (int axis = 0; axis < 3; ++axis)
                    c[axis] = centre[axis] + size * random.uniform(-0.5, 0.5);
            const Double3 e1{corner[1][0] - corner[0][0], corner[1][1] - corner[0][1],
                             corner[1][2] - corner[0][2]};
            const Double3 e2{corner[2][0] - corner[0][0], corner[2][1] - corner[0][1],
                             corner[2][2] - corner[0][2]};
            const Double3 normal{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                 e1[0] * e2[1] - e1[1] * e2[0]};
            const double length2 = normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2];
            if (length2 >= 0.01 * size * size * size * size) break;
        }
        for (const auto& c : corner) mesh.positions.push_back(to_float(c));
    }
    return mesh;
}

Mesh make_closed_fan(const GeneratorParams& params) {
    const uint64_t valence = params.integer("valence");
    const double radius = params.real("radius");
    Mesh mesh;
    mesh.positions.reserve(valence + 1);
    mesh.indices.reserve(valence * 3);
    mesh.positions.push_back({0.0f, 0.0f, 0.0f});
    for (uint64_t k = 0; k < valence; ++k) {
        const SinCos sc = sin_cos_turn(k, valence);
        mesh.positions.push_back(to_float({radius * sc.cos, radius * sc.sin, 0.0}));
    }
    const auto rim = static_cast<uint32_t>(valence);
    for (uint32_t k = 0; k < rim; ++k)
        mesh.indices.insert(mesh.indices.end(), {0u, 1 + k, 1 + (k + 1) % rim});
    return mesh;
}

// Twice the signed area of (a, b, c) projected on xy.
double orient2d(const Vec3& a, const Vec3& b, const Vec3& c) {
    return (static_cast<double>(b[0]) - a[0]) * (static_cast<double>(c[1]) - a[1]) -
           (static_cast<double>(b[1]) - a[1]) * (static_cast<double>(c[0]) - a[0]);
}

Mesh make_subdivided_square(const GeneratorParams& params) {
    const uint64_t target = params.integer("triangles") & ~uint64_t{1};
    const double size = params.real("size");
    const double z_variation = params.real("z_variation");
    // Coordinates on a power-of-two grid: every sum of two fits 24 bits, so midpoints are exact.
    const double step = std::ldexp(1.0, std::ilogb(size) - 22);
    const double z_step = z_variation > 0 ? std::ldexp(1.0, std::ilogb(z_variation) - 22) : 1.0;
    auto snap = [](double value, double grid) { return std::nearbyint(value / grid) * grid; };
    const auto half = static_cast<float>(snap(0.5 * size, step));
    Random random(params.seed());

    Mesh mesh;
    mesh.positions = {{-half, -half, 0.0f}, {half, -half, 0.0f}, {half, half, 0.0f}, {-half, half, 0.0f}};
    mesh.indices = {0, 1, 2, 0, 2, 3};
    const uint64_t insertions = (target - 2) / 2;
    mesh.positions.reserve(4 + insertions);
    mesh.indices.reserve(target * 3);

    // Largest triangle first (ties: lowest index), so no region is split much more than another.
    using Entry = std::pair<double, uint32_t>;
    auto smaller = [](const Entry& a, const Entry& b) {
        return a.first < b.first || (a.first == b.first && a.second > b.second);
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(smaller)> largest(smaller);
    auto area_of = [&](uint32_t triangle) {
        const uint32_t* v = &mesh.indices[3 * static_cast<size_t>(triangle)];
        return orient2d(mesh.positions[v[0]], mesh.positions[v[1]], mesh.positions[v[2]]);
    };
    largest.push({area_of(0), 0});
    largest.push({area_of(1), 1});

    uint64_t inserted = 0;
    while (inserted < insertions && !largest.empty()) {
        const auto [parent_area, triangle] = largest.top();
        largest.pop();
        const uint32_t a = mesh.indices[3 * static_cast<size_t>(triangle)];
        const uint32_t b = mesh.indices[3 * static_cast<size_t>(triangle) + 1];
        const uint32_t c = mesh.indices[3 * static_cast<size_t>(triangle) + 2];
        const Vec3 pa = mesh.positions[a], pb = mesh.positions[b], pc = mesh.positions[c];
        bool placed = false;
        Vec3 point{};
        for (int attempt = 0; attempt < 32 && !placed; ++attempt) {
            // Barycentrics r_i / sum(r) with r_i in [1, 2): each weight in [0.2, 0.5].
            const double r0 = random.uniform(1, 2), r1 = random.uniform(1, 2), r2 = random.uniform(1, 2);
            const double z = z_variation > 0 ? random.uniform(-z_variation, z_variation) : 0.0;
            const double sum = r0 + r1 + r2;
            const double x = (r0 * pa[0] + r1 * pb[0] + r2 * pc[0]) / sum;
            const double y = (r0 * pa[1] + r1 * pb[1] + r2 * pc[1]) / sum;
            point = {static_cast<float>(snap(x, step)), static_cast<float>(snap(y, step)),
                     static_cast<float>(z_variation > 0 ? snap(z, z_step) : 0.0)};
            // Strictly inside and away from every edge: each child keeps a tenth of the area.
            const double minimum = 0.1 * parent_area;
            placed = orient2d(pa, pb, point) > minimum && orient2d(pb, pc, point) > minimum &&
                     orient2d(pc, pa, point) > minimum;
        }
        if (!placed) continue;  // too small for the grid; leave it whole
        const auto p = static_cast<uint32_t>(mesh.positions.size());
        mesh.positions.push_back(point);
        const auto first_new = static_cast<uint32_t>(mesh.triangle_count());
        mesh.indices[3 * static_cast<size_t>(triangle) + 2] = p;  // (a, b, p)
        mesh.indices.insert(mesh.indices.end(), {b, c, p, c, a, p});
        largest.push({area_of(triangle), triangle});
        largest.push({area_of(first_new), first_new});
        largest.push({area_of(first_new + 1), first_new + 1});
        ++inserted;
    }
    return mesh;
}

Mesh make_degenerate_mix(const GeneratorParams& params) {
    const uint64_t count = params.integer("count");
    const uint64_t triangles = 8 * count;
    uint64_t columns = 1;
    while (columns * columns < triangles) ++columns;
    const uint64_t rows = (triangles + columns - 1) / columns;
    Mesh mesh;
    mesh.positions.reserve(triangles * 3);
    mesh.indices.reserve(triangles * 3);
    for (uint64_t j = 0; j < triangles; ++j) {
        const double x = static_cast<double>(j % columns) - 0.5 * static_cast<double>(columns);
        const double y = static_cast<double>(j / columns) - 0.5 * static_cast<double>(rows);
        auto at = [&](double dx, double dy) { return to_float({x + dx, y + dy, 0.0}); };
        const auto base = static_cast<uint32_t>(mesh.positions.size());
        switch (j % 8) {
            case 1:  // zero area: three equal positions
                mesh.positions.insert(mesh.positions.end(), {at(0.5, 0.5), at(0.5, 0.5), at(0.5, 0.5)});
                mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
                break;
            case 3:  // collinear: equal y and z
                mesh.positions.insert(mesh.positions.end(), {at(0.1, 0.5), at(0.5, 0.5), at(0.9, 0.5)});
                mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
                break;
            case 5:  // repeated index
                mesh.positions.insert(mesh.positions.end(), {at(0.1, 0.1), at(0.9, 0.9)});
                mesh.indices.insert(mesh.indices.end(), {base, base, base + 1});
                break;
            case 7: {  // NaN in x: inactive
                Vec3 first = at(0.1, 0.1);
                first[0] = quiet_nan;
                mesh.positions.insert(mesh.positions.end(), {first, at(0.9, 0.1), at(0.1, 0.9)});
                mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
                break;
            }
            default:
                mesh.positions.insert(mesh.positions.end(), {at(0.1, 0.1), at(0.9, 0.1), at(0.1, 0.9)});
                mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
                break;
        }
    }
    return mesh;
}

// ---------------------------------------------------------------------------------------------
// AABB generators

model::Aabb box(const Double3& centre, const Double3& half) {
    return {{static_cast<float>(centre[0] - half[0]), static_cast<float>(centre[1] - half[1]),
             static_cast<float>(centre[2] - half[2]), static_cast<float>(centre[0] + half[0]),
             static_cast<float>(centre[1] + half[1]), static_cast<float>(centre[2] + half[2])}};
}

std::vector<model::Aabb> make_box_grid(const GeneratorParams& params) {
    const uint64_t nx = params.integer("nx");
    const uint64_t ny = params.integer("ny");
    const double size = params.real("size");
    const double fill = params.real("fill");
    const double cell_x = size / static_cast<double>(nx);
    const double cell_y = size / static_cast<double>(ny);
    const Double3 half{0.5 * fill * cell_x, 0.5 * fill * cell_y, 0.5 * fill * std::min(cell_x, cell_y)};
    std::vector<model::Aabb> boxes;
    boxes.reserve(nx * ny);
    for (uint64_t j = 0; j < ny; ++j)
        for (uint64_t i = 0; i < nx; ++i)
            boxes.push_back(box({-0.5 * size + (static_cast<double>(i) + 0.5) * cell_x,
                                 -0.5 * size + (static_cast<double>(j) + 0.5) * cell_y, 0.0},
                                half));
    return boxes;
}

std::vector<model::Aabb> make_box_scatter(const GeneratorParams& params) {
    const uint64_t count = params.integer("count");
    const double extent = params.real("extent");
    const double size = params.real("size");
    Random random(params.seed());
    std::vector<model::Aabb> boxes;
    boxes.reserve(count);
    for (uint64_t n = 0; n < count; ++n) {
        const Double3 centre{random.uniform(-extent, extent), random.uniform(-extent, extent),
                             random.uniform(-extent, extent)};
        boxes.push_back(box(centre, {0.5 * size, 0.5 * size, 0.5 * size}));
    }
    return boxes;
}

model::Matrix3x4 rotation_y(double radians) {
    const SinCos sc = sin_cos(radians);
    return {static_cast<float>(sc.cos),  0, static_cast<float>(sc.sin), 0, 0, 1, 0, 0,
            static_cast<float>(-sc.sin), 0, static_cast<float>(sc.cos), 0};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Bounds and transforms

void Bounds::add(double x, double y, double z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
    const Double3 p{x, y, z};
    for (int axis = 0; axis < 3; ++axis) {
        min[axis] = std::min(min[axis], p[axis]);
        max[axis] = std::max(max[axis], p[axis]);
    }
}

void Bounds::add(const Bounds& other) {
    if (other.empty()) return;
    add(other.min[0], other.min[1], other.min[2]);
    add(other.max[0], other.max[1], other.max[2]);
}

std::array<double, 3> Bounds::centre() const {
    if (empty()) return {0, 0, 0};
    return {0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1]), 0.5 * (min[2] + max[2])};
}

std::array<double, 3> Bounds::extent() const {
    if (empty()) return {0, 0, 0};
    return {max[0] - min[0], max[1] - min[1], max[2] - min[2]};
}

double Bounds::radius() const {
    const auto e = extent();
    return 0.5 * std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

Bounds mesh_bounds(const Mesh& mesh) {
    Bounds bounds;
    std::vector<bool> seen(mesh.positions.size(), false);
    for (const uint32_t index : mesh.indices) {
        if (index >= mesh.positions.size() || seen[index]) continue;
        seen[index] = true;
        const Vec3& p = mesh.positions[index];
        bounds.add(p[0], p[1], p[2]);
    }
    return bounds;
}

Bounds aabb_bounds(std::span<const model::Aabb> aabbs) {
    Bounds bounds;
    for (const auto& aabb : aabbs) {
        if (std::isnan(aabb.min_max[0])) continue;
        bounds.add(aabb.min_max[0], aabb.min_max[1], aabb.min_max[2]);
        bounds.add(aabb.min_max[3], aabb.min_max[4], aabb.min_max[5]);
    }
    return bounds;
}

std::array<double, 3> transform_point(const model::Matrix3x4& m, const std::array<double, 3>& p) {
    return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3], m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
            m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
}

Bounds transform_bounds(const Bounds& bounds, const model::Matrix3x4& transform) {
    Bounds result;
    if (bounds.empty()) return result;
    for (int corner = 0; corner < 8; ++corner) {
        const Double3 p{(corner & 1) ? bounds.max[0] : bounds.min[0],
                        (corner & 2) ? bounds.max[1] : bounds.min[1],
                        (corner & 4) ? bounds.max[2] : bounds.min[2]};
        const Double3 q = transform_point(transform, p);
        result.add(q[0], q[1], q[2]);
    }
    return result;
}

model::Matrix3x4 compose(const model::Matrix3x4& a, const model::Matrix3x4& b) {
    model::Matrix3x4 result{};
    for (int row = 0; row < 3; ++row) {
        for (int column = 0; column < 4; ++column) {
            double value = column == 3 ? static_cast<double>(a[row * 4 + 3]) : 0.0;
            for (int k = 0; k < 3; ++k)
                value += static_cast<double>(a[row * 4 + k]) * static_cast<double>(b[k * 4 + column]);
            result[row * 4 + column] = static_cast<float>(value);
        }
    }
    return result;
}

// ---------------------------------------------------------------------------------------------
// Parameters

GeneratorParams::GeneratorParams(const model::GeneratorCall& call, model::GeneratorUse use,
                                 std::string pointer)
    : spec_(model::find_generator(use, call.kind)),
      call_(&call),
      pointer_(std::move(pointer)),
      seed_(call.seed) {
    if (spec_ == nullptr) {
        std::string known;
        for (const auto& spec : model::generator_specs())
            if (spec.use == use) known += (known.empty() ? "" : ", ") + std::string(spec.kind);
        throw SceneError{pointer_ + "/kind",
                         "unknown " + std::string(model::to_string(use)) + " generator '" + call.kind +
                             "' (known: " + known + ")",
                         {}};
    }
    for (const auto& [name, value] : call.params) {
        const auto found = std::find_if(spec_->params.begin(), spec_->params.end(),
                                        [&](const model::ParamSpec& p) { return p.name == name; });
        if (found == spec_->params.end())
            throw SceneError{
                pointer_to(name), "generator '" + call.kind + "' has no parameter '" + name + "'", {}};
        if (!(value >= found->min_value && value <= found->max_value))
            throw SceneError{pointer_to(name),
                             "parameter '" + name + "' = " + format_number(value) + " is outside [" +
                                 format_number(found->min_value) + ", " + format_number(found->max_value) +
                                 "]",
                             {}};
        if (found->integer && std::floor(value) != value)
            throw SceneError{pointer_to(name),
                             "parameter '" + name + "' = " + format_number(value) + " must be an integer",
                             {}};
    }
    for (const auto& p : spec_->params)
        if (p.required && !call.params.contains(std::string(p.name)))
            throw SceneError{
                pointer_, "generator '" + call.kind + "' needs parameter '" + std::string(p.name) + "'", {}};
}

double GeneratorParams::real(std::string_view name) const {
    const auto found = call_->params.find(std::string(name));
    if (found != call_->params.end()) return found->second;
    for (const auto& p : spec_->params)
        if (p.name == name) return p.default_value;
    throw SceneError{pointer_,
                     "internal: generator '" + call_->kind + "' has no parameter '" + std::string(name) + "'",
                     {}};
}

uint64_t GeneratorParams::integer(std::string_view name) const {
    return static_cast<uint64_t>(real(name));
}

// ---------------------------------------------------------------------------------------------
// Entry points

Mesh generate_triangles(const model::GeneratorCall& call, const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::triangles, pointer);
    if (call.kind == "grid") return make_grid(params);
    if (call.kind == "icosphere") return make_icosphere(params);
    if (call.kind == "soup") return make_soup(params);
    if (call.kind == "closed_fan") return make_closed_fan(params);
    if (call.kind == "subdivided_square") return make_subdivided_square(params);
    if (call.kind == "degenerate_mix") return make_degenerate_mix(params);
    throw SceneError{pointer + "/kind", "triangle generator '" + call.kind + "' is not implemented", {}};
}

std::vector<model::Aabb> generate_aabbs(const model::GeneratorCall& call, const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::aabbs, pointer);
    if (call.kind == "box_grid") return make_box_grid(params);
    if (call.kind == "box_scatter") return make_box_scatter(params);
    throw SceneError{pointer + "/kind", "AABB generator '" + call.kind + "' is not implemented", {}};
}

std::vector<model::Matrix3x4> generate_instance_transforms(const model::GeneratorCall& call,
                                                           const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::instances, pointer);
    const uint64_t count = params.integer("count");
    std::vector<model::Matrix3x4> transforms;
    transforms.reserve(count);
    if (call.kind == "grid") {
        const double spacing = params.real("spacing");
        uint64_t columns = 1;
        while (columns * columns < count) ++columns;
        const uint64_t rows = (count + columns - 1) / columns;
        for (uint64_t n = 0; n < count; ++n) {
            const double x =
                (static_cast<double>(n % columns) - 0.5 * static_cast<double>(columns - 1)) * spacing;
            const double z =
                (static_cast<double>(n / columns) - 0.5 * static_cast<double>(rows - 1)) * spacing;
            transforms.push_back(
                {1, 0, 0, static_cast<float>(x), 0, 1, 0, 0, 0, 0, 1, static_cast<float>(z)});
        }
        return transforms;
    }
    if (call.kind == "scatter") {
        const double extent = params.real("extent");
        const double min_scale = params.real("min_scale");
        const double max_scale = params.real("max_scale");
        if (min_scale > max_scale)
            throw SceneError{params.pointer_to("min_scale"),
                             "min_scale " + format_number(min_scale) + " is larger than max_scale " +
                                 format_number(max_scale),
                             {}};
        Random random(params.seed());
        for (uint64_t n = 0; n < count; ++n) {
            const double x = random.uniform(-extent, extent);
            const double z = random.uniform(-extent, extent);
            const SinCos sc = sin_cos(random.uniform(0, 2 * pi));
            const double scale = random.uniform(min_scale, max_scale);
            transforms.push_back({static_cast<float>(scale * sc.cos), 0, static_cast<float>(scale * sc.sin),
                                  static_cast<float>(x), 0, static_cast<float>(scale), 0, 0,
                                  static_cast<float>(-scale * sc.sin), 0, static_cast<float>(scale * sc.cos),
                                  static_cast<float>(z)});
        }
        return transforms;
    }
    throw SceneError{pointer + "/kind", "instance generator '" + call.kind + "' is not implemented", {}};
}

void apply_deformation(const model::GeneratorCall& call, uint32_t step, std::span<Vec3> positions,
                       const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::deformation, pointer);
    if (call.kind == "wave") {
        const double amplitude = params.real("amplitude");
        const double wavelength = params.real("wavelength");
        const double phase = params.real("phase") + static_cast<double>(step);
        for (Vec3& p : positions) {
            if (!finite(p)) continue;
            const double angle = 2.0 * pi * (static_cast<double>(p[0]) + p[1]) / wavelength + phase;
            if (!(std::fabs(angle) < 1e6))
                throw SceneError{
                    params.pointer_to("wavelength"),
                    "wave phase " + format_number(angle) + " is too large (positions / wavelength)",
                    {}};
            p[2] = static_cast<float>(p[2] + amplitude * sin_cos(angle).sin);
        }
        return;
    }
    if (call.kind == "jitter") {
        const double amount = params.real("amount");
        Random random(mix_seed(params.seed(), step));
        for (Vec3& p : positions) {
            const double dx = random.uniform(-amount, amount);
            const double dy = random.uniform(-amount, amount);
            const double dz = random.uniform(-amount, amount);
            if (!finite(p)) continue;
            p = to_float({p[0] + dx, p[1] + dy, p[2] + dz});
        }
        return;
    }
    throw SceneError{pointer + "/kind", "deformation '" + call.kind + "' is not implemented", {}};
}

void apply_motion(const model::GeneratorCall& call, uint32_t frame, std::span<model::Matrix3x4> transforms,
                  const std::string& pointer) {
    const GeneratorParams params(call, model::GeneratorUse::motion, pointer);
    if (call.kind == "orbit") {
        const model::Matrix3x4 rotation = rotation_y(degrees_to_radians(params.real("degrees")));
        for (auto& m : transforms) m = compose(rotation, m);
        return;
    }
    if (call.kind == "jitter") {
        const double amount = params.real("amount");
        Random random(mix_seed(params.seed(), frame));
        for (auto& m : transforms)
            for (int row = 0; row < 3; ++row)
                m[row * 4 + 3] = static_cast<float>(m[row * 4 + 3] + random.uniform(-amount, amount));
        return;
    }
    throw SceneError{pointer + "/kind", "motion '" + call.kind + "' is not implemented", {}};
}

void apply_order(model::PrimitiveOrder order, uint64_t order_seed, Mesh& mesh) {
    const size_t triangles = mesh.triangle_count();
    if (order == model::PrimitiveOrder::as_generated || triangles < 2) return;
    std::vector<uint32_t> permutation(triangles);
    std::iota(permutation.begin(), permutation.end(), 0u);
    if (order == model::PrimitiveOrder::shuffled) {
        Random random(order_seed);
        for (size_t i = triangles - 1; i > 0; --i)
            std::swap(permutation[i], permutation[random.below(i + 1)]);
    } else {
        // Morton code (21 bits per axis) of each centroid within the bounds of all centroids.
        std::vector<Double3> centroids(triangles);
        Bounds bounds;
        for (size_t t = 0; t < triangles; ++t) {
            Double3 sum{0, 0, 0};
            for (int k = 0; k < 3; ++k) {
                const Vec3& p = mesh.positions[mesh.indices[3 * t + k]];
                for (int axis = 0; axis < 3; ++axis) sum[axis] += p[axis];
            }
            centroids[t] = {sum[0] / 3, sum[1] / 3, sum[2] / 3};
            bounds.add(centroids[t][0], centroids[t][1], centroids[t][2]);
        }
        auto spread = [](uint64_t v) {  // 21 bits -> every third bit
            v &= 0x1FFFFF;
            v = (v | v << 32) & 0x1F00000000FFFFull;
            v = (v | v << 16) & 0x1F0000FF0000FFull;
            v = (v | v << 8) & 0x100F00F00F00F00Full;
            v = (v | v << 4) & 0x10C30C30C30C30C3ull;
            v = (v | v << 2) & 0x1249249249249249ull;
            return v;
        };
        const Double3 extent = bounds.extent();
        std::vector<std::pair<uint64_t, uint32_t>> keyed(triangles);
        for (size_t t = 0; t < triangles; ++t) {
            uint64_t code = ~uint64_t{0};  // non-finite centroids go last
            const Double3& c = centroids[t];
            if (std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2])) {
                code = 0;
                for (int axis = 0; axis < 3; ++axis) {
                    const double unit = extent[axis] > 0 ? (c[axis] - bounds.min[axis]) / extent[axis] : 0.0;
                    const auto cell = static_cast<uint64_t>(std::clamp(unit * 2097151.0, 0.0, 2097151.0));
                    code |= spread(cell) << (2 - axis);
                }
            }
            keyed[t] = {code, static_cast<uint32_t>(t)};
        }
        std::sort(keyed.begin(), keyed.end());
        for (size_t t = 0; t < triangles; ++t) permutation[t] = keyed[t].second;
    }
    std::vector<uint32_t> reordered(mesh.indices.size());
    for (size_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k)
            reordered[3 * t + k] = mesh.indices[3 * static_cast<size_t>(permutation[t]) + k];
    mesh.indices.swap(reordered);
}

}  // namespace asb::scene
