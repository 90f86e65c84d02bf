// The fuzz case generator (generate.hpp). Every choice comes from one seeded stream, in a fixed
// order, so a seed names its case. The case is built valid by construction (the loader's rules,
// cases/README.md "What the loader rejects"); the unit test checks that over many seeds.
#include "fuzz/generate.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "fuzz/geometry_math.hpp"
#include "model/load_tables.hpp"
#include "scene/random.hpp"

namespace asb::fuzz {
namespace {

using model::Vec3;
using scene::Random;

constexpr float nan_value = std::numeric_limits<float>::quiet_NaN();

class Chooser {
  public:
    explicit Chooser(uint64_t seed) : random_(seed) {}
    bool chance(double p) { return random_.unit() < p; }
    uint32_t below(uint32_t bound) { return static_cast<uint32_t>(random_.below(bound)); }
    uint32_t between(uint32_t low, uint32_t high) { return low + below(high - low + 1); }  // inclusive
    double uniform(double low, double high) { return random_.uniform(low, high); }
    // A value on a grid of `step`, in [low, high]: short numbers, and fp16/snorm friendly.
    float grid(double low, double high, double step) {
        const auto steps = static_cast<uint32_t>(std::floor((high - low) / step));
        return static_cast<float>(low + step * below(steps + 1));
    }
    template <typename T>
    const T& pick(const std::vector<T>& values) {
        return values[below(static_cast<uint32_t>(values.size()))];
    }

  private:
    Random random_;
};

bool two_components(model::VertexFormat f) {
    using F = model::VertexFormat;
    return f == F::r32g32_sfloat || f == F::r16g16_sfloat || f == F::r16g16_snorm;
}
bool snorm(model::VertexFormat f) {
    using F = model::VertexFormat;
    return f == F::r16g16b16a16_snorm || f == F::r16g16_snorm;
}
uint32_t format_size(model::VertexFormat f) {
    return model::vertex_format_info(f).size;
}
uint32_t component_size(model::VertexFormat f) {
    return model::vertex_format_info(f).component_size;
}

// A random rotation (Euler degrees), scale and translation as a 3x4 matrix.
model::Matrix3x4 random_affine(Chooser& c, double max_translate, bool allow_mirror) {
    const Vec3 degrees{c.grid(-180, 180, 15), c.grid(-180, 180, 15), c.grid(-180, 180, 15)};
    Vec3 scale{1, 1, 1};
    if (c.chance(0.3)) scale = {c.grid(0.5, 2, 0.25), c.grid(0.5, 2, 0.25), c.grid(0.5, 2, 0.25)};
    if (allow_mirror && c.chance(0.2)) scale[c.below(3)] *= -1;
    const Vec3 translate{c.grid(-max_translate, max_translate, 0.25), c.grid(-max_translate, max_translate, 0.25),
                         c.grid(-max_translate, max_translate, 0.25)};
    return compose_transform(translate, degrees, scale);
}

model::Matrix3x4 instance_transform(Chooser& c) {
    const double kind = c.uniform(0, 1);
    if (kind < 0.3) return model::identity_3x4;
    if (kind < 0.55) {
        model::Matrix3x4 m = model::identity_3x4;
        for (int row = 0; row < 3; ++row) m[row * 4 + 3] = c.grid(-4, 4, 0.5);
        return m;
    }
    if (kind < 0.85) return random_affine(c, 4, true);
    if (kind < 0.93) {  // near-singular: one axis squashed
        Vec3 scale{1, 1, 1};
        scale[c.below(3)] = c.chance(0.5) ? 1e-3f : 1e-2f;
        return compose_transform({c.grid(-2, 2, 0.5), c.grid(-2, 2, 0.5), 0}, {0, 0, c.grid(-90, 90, 30)}, scale);
    }
    model::Matrix3x4 m = model::identity_3x4;  // far from the origin
    m[c.below(3) * 4 + 3] = static_cast<float>((c.chance(0.5) ? 1 : -1) * std::pow(10.0, c.between(3, 6)));
    return m;
}

// The scene lays the data out after primitive_offset (and firstVertex) bytes of padding; the
// loader checks the range against the data as if the data started at the buffer's start. So a
// range with an offset gets an explicit count and, after the primitives, as much unused data as
// the offset skips (far behind the scene): both read it the same way, and a driver that shifts
// twice reads inside the buffer.
void pad_for_range(model::RangeInfo& range, const model::TriangleGeometry& t, model::InlineTriangles& data,
                   uint32_t primitives) {
    if (!range.primitive_count) range.primitive_count = primitives;
    const Vec3 unused{0, 0, two_components(t.vertex_format) ? 0.0f : -0.875f};
    if (t.index_type == model::IndexType::none) {
        const uint32_t stride = t.vertex_stride ? t.vertex_stride : format_size(t.vertex_format);
        const uint32_t skipped = (range.primitive_offset + range.first_vertex * stride + stride - 1) / stride;
        data.positions.insert(data.positions.end(), 3 * ((skipped + 2) / 3), unused);
        return;
    }
    const uint32_t index_size = t.index_type == model::IndexType::uint16 ? 2 : 4;
    const uint32_t skipped = range.primitive_offset / index_size;
    data.indices.insert(data.indices.end(), 3 * ((skipped + 2) / 3), 0u);
    data.positions.insert(data.positions.end(), range.first_vertex, unused);
}

model::Geometry triangle_geometry(Chooser& c, const GenerateOptions& o, const std::string& name) {
    using F = model::VertexFormat;
    model::Geometry g;
    g.name = name;
    model::TriangleGeometry t;
    t.vertex_format = F::r32g32b32_sfloat;
    if (c.chance(o.odd_format_weight))
        t.vertex_format = c.pick(std::vector<F>{F::r32g32_sfloat, F::r16g16b16a16_sfloat, F::r16g16b16a16_snorm,
                                                F::r16g16_sfloat, F::r16g16_snorm});
    const bool flat = two_components(t.vertex_format);
    const double extent = snorm(t.vertex_format) ? 1.0 : 3.0;
    const uint32_t primitives = c.between(1, o.max_primitives);
    // Triangles: a centre, and three corners around it.
    std::vector<std::array<Vec3, 3>> triangles;
    for (uint32_t p = 0; p < primitives; ++p) {
        const double size = std::min(extent, 0.25 * c.between(1, 4));
        const double cx = c.grid(-extent + size, extent - size, 0.125);
        const double cy = c.grid(-extent + size, extent - size, 0.125);
        const double cz = flat ? 0 : c.grid(-extent + size, extent - size, 0.125);
        std::array<Vec3, 3> tri{};
        for (auto& v : tri)
            v = {static_cast<float>(cx + c.grid(-size, size, 0.125)), static_cast<float>(cy + c.grid(-size, size, 0.125)),
                 flat ? 0.0f : static_cast<float>(cz + c.grid(-size, size, 0.125))};
        if (c.chance(o.degenerate_weight)) {
            if (c.chance(0.5)) tri[2] = tri[1];  // repeated vertex
            else  // collinear: the midpoint of the other two
                for (int k = 0; k < 3; ++k) tri[2][k] = 0.5f * (tri[0][k] + tri[1][k]);
        }
        if (!snorm(t.vertex_format) && c.chance(o.inactive_weight)) tri[c.below(3)][0] = nan_value;
        triangles.push_back(tri);
    }
    model::InlineTriangles data;
    t.index_type = c.pick(std::vector<model::IndexType>{model::IndexType::none, model::IndexType::uint16,
                                                        model::IndexType::uint32});
    if (t.index_type == model::IndexType::none) {
        for (const auto& tri : triangles) data.positions.insert(data.positions.end(), tri.begin(), tri.end());
    } else {
        // Shared corners stay shared: each distinct position once, in a shuffled order.
        for (const auto& tri : triangles)
            for (const auto& v : tri) {
                auto found = std::find_if(data.positions.begin(), data.positions.end(), [&](const Vec3& p) {
                    return std::memcmp(p.data(), v.data(), sizeof v) == 0;
                });
                if (found == data.positions.end()) {
                    data.positions.push_back(v);
                    found = data.positions.end() - 1;
                }
                data.indices.push_back(static_cast<uint32_t>(found - data.positions.begin()));
            }
        for (size_t k = data.positions.size(); k > 1; --k) {  // Fisher-Yates, remapping the indices
            const auto j = c.below(static_cast<uint32_t>(k));
            std::swap(data.positions[k - 1], data.positions[j]);
            for (auto& index : data.indices)
                if (index == k - 1) index = j;
                else if (index == j) index = static_cast<uint32_t>(k - 1);
        }
    }
    const uint32_t size = format_size(t.vertex_format), component = component_size(t.vertex_format);
    if (c.chance(o.layout_weight)) t.vertex_stride = size + component * c.between(0, 4);
    if (c.chance(o.layout_weight)) {
        const uint32_t unit = t.index_type == model::IndexType::uint16   ? 2
                              : t.index_type == model::IndexType::uint32 ? 4
                                                                         : component;
        g.range.primitive_offset = unit * c.between(1, 6);
    }
    if (c.chance(o.layout_weight)) g.range.first_vertex = c.between(1, 5);
    if (c.chance(o.layout_weight)) g.range.primitive_count = c.between(0, primitives);
    if (g.range.primitive_offset || g.range.first_vertex) pad_for_range(g.range, t, data, primitives);
    if (c.chance(o.transform_weight)) {
        t.transform = random_affine(c, 2, true);
        if (c.chance(o.layout_weight)) g.range.transform_offset = 16 * c.between(1, 3);
    }
    t.source = std::move(data);
    g.data = std::move(t);
    return g;
}

model::Geometry aabb_geometry(Chooser& c, const GenerateOptions& o, const std::string& name) {
    model::Geometry g;
    g.name = name;
    model::AabbGeometry a;
    a.shape = c.chance(0.5) ? model::AabbShape::box : model::AabbShape::sphere;
    if (c.chance(o.layout_weight)) a.stride = 24 + 8 * c.between(1, 3);
    std::vector<model::Aabb> boxes;
    const uint32_t primitives = c.between(1, o.max_primitives);
    for (uint32_t p = 0; p < primitives; ++p) {
        model::Aabb box{};
        for (int axis = 0; axis < 3; ++axis) {
            const float low = c.grid(-3, 2.5, 0.125);
            box.min_max[axis] = low;
            box.min_max[axis + 3] = low + (c.chance(o.degenerate_weight) ? 0.0f : c.grid(0.125, 1.5, 0.125));
        }
        if (c.chance(o.inactive_weight)) box.min_max[0] = nan_value;
        boxes.push_back(box);
    }
    if (c.chance(o.layout_weight)) g.range.primitive_offset = a.stride * c.between(1, 2);
    if (c.chance(o.layout_weight)) g.range.primitive_count = c.between(0, primitives);
    if (g.range.primitive_offset) {  // as for triangles (pad_for_range)
        if (!g.range.primitive_count) g.range.primitive_count = primitives;
        boxes.insert(boxes.end(), g.range.primitive_offset / a.stride, model::Aabb{{-0.5f, -0.5f, -9, 0.5f, 0.5f, -8.5f}});
    }
    a.source = std::move(boxes);
    g.data = std::move(a);
    return g;
}

uint32_t random_build_flags(Chooser& c, bool update, bool compaction) {
    uint32_t flags = 0;
    const uint32_t preference = c.below(3);
    if (preference == 1) flags |= model::build_flag::prefer_fast_trace;
    if (preference == 2) flags |= model::build_flag::prefer_fast_build;
    if (update || c.chance(0.15)) flags |= model::build_flag::allow_update;
    if (compaction || c.chance(0.15)) flags |= model::build_flag::allow_compaction;
    if (c.chance(0.1)) flags |= model::build_flag::low_memory;
    return flags;
}

uint32_t random_ray_flags(Chooser& c) {
    using namespace model::ray_flag;
    uint32_t flags = 0;
    const uint32_t opacity[] = {0, opaque, no_opaque, cull_opaque, cull_no_opaque};
    flags |= opacity[c.below(5)];
    const uint32_t triangles[] = {0, skip_triangles, cull_back_facing_triangles, cull_front_facing_triangles};
    flags |= triangles[c.below(4)];
    if (!(flags & skip_triangles) && c.chance(0.15)) flags |= skip_aabbs;
    if (c.chance(0.25)) flags |= terminate_on_first_hit;
    if (c.chance(0.25)) flags |= skip_closest_hit_shader;
    return flags;
}

// The instances: each refers to a BLAS (or none), with every field drawn.
void add_instances(Chooser& c, const GenerateOptions& o, model::Case& k, const std::vector<bool>& blas_is_aabbs) {
    const uint32_t count = c.between(1, o.max_instances);
    for (uint32_t i = 0; i < count; ++i) {
        model::Instance instance;
        const uint32_t b = c.below(static_cast<uint32_t>(k.blases.size()));
        if (!c.chance(0.05)) instance.blas = k.blases[b].name;
        instance.transform = instance_transform(c);
        if (c.chance(0.3)) instance.custom_index = c.below(1u << 24);
        if (c.chance(0.3)) instance.mask = c.below(256);
        // Triangle instances use hit groups 0..9, AABB instances 12..21 (sbt_offset + g * stride +
        // batch offset with g < 3, stride and batch offset < 3): the two never share a group.
        instance.sbt_offset = (blas_is_aabbs[b] ? 12 : 0) + (c.chance(0.3) ? c.between(0, 3) : 0);
        using namespace model::instance_flag;
        if (c.chance(0.15)) instance.flags |= triangle_facing_cull_disable;
        if (c.chance(0.15)) instance.flags |= triangle_flip_facing;
        const uint32_t opacity[] = {0, force_opaque, force_no_opaque};
        if (c.chance(0.3)) instance.flags |= opacity[c.below(3)];
        k.tlas.instances.push_back(instance);
    }
}

// A point of primitive `p` of a geometry in world space under `instance`, where it is active.
std::optional<Vec3> aim_point(Chooser& c, const model::Case& k, const model::Instance& instance) {
    const auto& blas = *std::find_if(k.blases.begin(), k.blases.end(),
                                     [&](const model::Blas& b) { return b.name == *instance.blas; });
    const std::string& geometry_name = blas.geometries[c.below(static_cast<uint32_t>(blas.geometries.size()))];
    const auto& g = *std::find_if(k.geometries.begin(), k.geometries.end(),
                                  [&](const model::Geometry& x) { return x.name == geometry_name; });
    const auto primitives = built_primitives(g);
    if (primitives.empty()) return std::nullopt;
    const auto& points = primitives[c.below(static_cast<uint32_t>(primitives.size()))];
    if (points.empty()) return std::nullopt;  // inactive
    // A random convex combination of the primitive's points (a triangle's corners, a box's corners).
    double w[3] = {c.uniform(0.2, 1), c.uniform(0.2, 1), c.uniform(0.2, 1)};
    const double sum = w[0] + w[1] + w[2];
    Vec3 local{};
    for (int axis = 0; axis < 3; ++axis)
        local[axis] = static_cast<float>((w[0] * points[0][axis] + w[1] * points[1][axis] + w[2] * points[2][axis]) / sum);
    return transform_point(instance.transform, local);
}

model::RayBatch ray_batch(Chooser& c, const GenerateOptions& o, const model::Case& k, const std::string& name,
                          uint32_t miss_shaders) {
    model::RayBatch batch;
    batch.name = name;
    std::vector<model::Ray> rays;
    const uint32_t count = c.between(1, o.max_rays);
    std::vector<const model::Instance*> aimable;
    for (const auto& entry : k.tlas.instances)
        if (const auto* instance = std::get_if<model::Instance>(&entry); instance && instance->blas)
            aimable.push_back(instance);
    for (uint32_t r = 0; r < count; ++r) {
        model::Ray ray;
        const Vec3 direction = random_direction(c.uniform(0, 1), c.uniform(0, 1));
        std::optional<Vec3> target;
        if (!aimable.empty() && c.chance(0.85)) target = aim_point(c, k, *aimable[c.below(static_cast<uint32_t>(aimable.size()))]);
        const double distance = c.grid(1, 12, 0.5);
        if (target) {
            for (int axis = 0; axis < 3; ++axis)
                ray.origin[axis] = static_cast<float>((*target)[axis] - distance * direction[axis]);
            if (c.chance(0.1)) ray.tmax = static_cast<float>(distance * c.grid(0.25, 1.75, 0.25));
        } else {
            for (int axis = 0; axis < 3; ++axis) ray.origin[axis] = c.grid(-6, 6, 0.5);
        }
        ray.direction = direction;
        if (c.chance(0.1)) ray.tmin = static_cast<float>(c.grid(0.125, 1, 0.125));
        if (ray.tmax < ray.tmin) ray.tmax = 1e30f;
        rays.push_back(ray);
    }
    batch.rays = std::move(rays);
    if (c.chance(o.ray_flag_weight)) batch.flags = random_ray_flags(c);
    if (c.chance(0.25)) batch.cull_mask = c.below(256);
    if (c.chance(0.25)) batch.sbt_offset = c.between(0, 2);
    if (c.chance(0.25)) batch.sbt_stride = c.between(0, 2);
    batch.miss_index = c.below(miss_shaders);
    if (c.chance(0.05)) {
        using namespace model::pipeline_flag;
        if (batch.flags & model::ray_flag::skip_triangles) batch.pipeline_flags = skip_triangles;
        else if (batch.flags & model::ray_flag::skip_aabbs) batch.pipeline_flags = skip_aabbs;
        else batch.pipeline_flags = c.chance(0.5) ? skip_triangles : skip_aabbs;
    }
    return batch;
}

// Hit groups: every group a (instance, geometry, batch) can reach, with an intersection shader
// exactly where AABBs reach it; the others drawn freely.
void add_sbt(Chooser& c, model::Case& k, const std::vector<bool>& blas_is_aabbs) {
    uint32_t groups = 1;
    std::vector<int> needs_intersection(32, -1);
    for (const auto& entry : k.tlas.instances) {
        const auto& instance = std::get<model::Instance>(entry);
        if (!instance.blas) continue;
        size_t b = 0;
        while (k.blases[b].name != *instance.blas) ++b;
        for (uint32_t g = 0; g < k.blases[b].geometries.size(); ++g)
            for (const auto& batch : k.ray_batches) {
                const uint32_t index = instance.sbt_offset + g * batch.sbt_stride + batch.sbt_offset;
                needs_intersection[index] = blas_is_aabbs[b] ? 1 : 0;
                groups = std::max(groups, index + 1);
            }
    }
    k.sbt.hit_groups.clear();
    for (uint32_t i = 0; i < groups; ++i) {
        model::HitGroup group;
        group.closest_hit = !c.chance(0.1);
        group.any_hit = c.chance(0.3);
        if (group.any_hit)
            group.any_hit_action = static_cast<model::AnyHitAction>(c.below(4));
        group.intersection = needs_intersection[i] == 1 || (needs_intersection[i] == -1 && c.chance(0.3));
        k.sbt.hit_groups.push_back(group);
    }
}

}  // namespace

model::Case generate_case(uint64_t seed, const GenerateOptions& o) {
    Chooser c(seed);
    model::Case k;
    k.name = "fuzz." + std::to_string(seed);
    k.description = "asbench fuzz, seed " + std::to_string(seed);
    k.tags = {"fuzz"};
    k.tier = model::Tier::quick;

    // Geometries, then BLASes over them (each BLAS of one kind).
    const uint32_t geometry_count = c.between(1, o.max_geometries);
    std::vector<std::string> triangles, aabbs;
    for (uint32_t i = 0; i < geometry_count; ++i) {
        const bool is_aabbs = c.chance(o.aabb_weight);
        const std::string name = "g" + std::to_string(i);
        k.geometries.push_back(is_aabbs ? aabb_geometry(c, o, name) : triangle_geometry(c, o, name));
        if (c.chance(0.3)) k.geometries.back().flags |= model::geometry_flag::opaque;
        if (c.chance(0.2)) k.geometries.back().flags |= model::geometry_flag::no_duplicate_any_hit;
        (is_aabbs ? aabbs : triangles).push_back(name);
    }
    std::vector<bool> blas_is_aabbs;
    for (const auto* kind : {&triangles, &aabbs}) {
        if (kind->empty()) continue;
        // One BLAS of the kind, or two where there is more than one geometry and room.
        const bool split = kind->size() > 1 && k.blases.size() + 2 <= o.max_blases && c.chance(0.4);
        std::vector<std::vector<std::string>> parts(split ? 2 : 1);
        for (size_t g = 0; g < kind->size(); ++g) parts[split ? g % 2 : 0].push_back((*kind)[g]);
        for (auto& part : parts) {
            model::Blas blas;
            blas.name = "b" + std::to_string(k.blases.size());
            blas.geometries = std::move(part);
            const bool compact = c.chance(o.step_weight);
            const bool update = kind == &triangles && c.chance(o.step_weight);
            blas.build_flags = random_build_flags(c, update, compact);
            blas.compact = compact;
            blas.serialize = c.chance(o.step_weight);
            if (update) {
                model::GeometryUpdate change;
                change.geometry = blas.geometries[c.below(static_cast<uint32_t>(blas.geometries.size()))];
                const auto& g = *std::find_if(k.geometries.begin(), k.geometries.end(),
                                              [&](const model::Geometry& x) { return x.name == change.geometry; });
                auto positions = std::get<model::InlineTriangles>(std::get<model::TriangleGeometry>(g.data).source).positions;
                const auto format = std::get<model::TriangleGeometry>(g.data).vertex_format;
                const int axis = two_components(format) ? 1 : 2;  // a moved vertex stays in the format's range
                const float shift = c.grid(-0.25, 0.25, 0.125);
                for (auto& p : positions)
                    if (!std::isnan(p[0]) && (!snorm(format) || std::abs(p[axis] + shift) <= 1)) p[axis] += shift;
                change.change = std::move(positions);
                blas.updates.push_back({{std::move(change)}});
            }
            k.blases.push_back(std::move(blas));
            blas_is_aabbs.push_back(kind == &aabbs);
        }
    }
    add_instances(c, o, k, blas_is_aabbs);
    k.tlas.build_flags = random_build_flags(c, false, false) & ~model::build_flag::allow_compaction;
    if (c.chance(o.step_weight)) {
        model::TlasFrame frame;
        model::GeneratorCall motion;
        motion.kind = "jitter";
        motion.params = {{"amount", 0.0625}};
        motion.seed = c.between(1, 1000);
        frame.motion = motion;
        k.tlas.frames.push_back(frame);
        if (c.chance(0.5)) {
            k.tlas.build_flags |= model::build_flag::allow_update;
            k.tlas.frames_as_update = true;
        }
    }

    const uint32_t miss_shaders = c.between(1, 3);
    k.sbt.miss_shaders = miss_shaders;
    const uint32_t batches = c.between(1, o.max_batches);
    for (uint32_t b = 0; b < batches; ++b) k.ray_batches.push_back(ray_batch(c, o, k, "r" + std::to_string(b), miss_shaders));
    add_sbt(c, k, blas_is_aabbs);

    if (c.chance(0.3)) k.check.probes.push_back(model::ProbeSet::builtins);
    if (c.chance(0.2)) {
        k.check.probes.push_back(model::ProbeSet::any_hit_log);
        // Room for every primitive of every instance reached four times (an intersection, a
        // sphere's two reports and a duplicate any-hit), so that no generated log overflows.
        const uint64_t room = 4ull * o.max_geometries * o.max_primitives * o.max_instances;
        k.check.any_hit_log_capacity = static_cast<uint32_t>(std::clamp<uint64_t>(room, 16, 1024));
    }
    if (c.chance(o.ray_query_weight)) k.check.apis.push_back(model::Api::ray_query);
    return k;
}

}  // namespace asb::fuzz
