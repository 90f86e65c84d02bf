#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "scene/content_hash.hpp"
#include "scene/encoding.hpp"
#include "scene/generators.hpp"
#include "scene/mesh_file.hpp"

namespace asb::scene {
namespace {

namespace fs = std::filesystem;

// A case geometry after generation or loading, in its final triangle order, and its encoding.
struct SourceGeometry {
    bool is_triangles = true;
    Mesh mesh;  // triangles: fp32 positions as given to the encoder
    std::vector<model::Aabb> aabbs;
    TriangleEncoding encoding;  // triangles
    Geometry encoded;
    Bounds bounds;                    // in acceleration-structure space (geometry transform applied)
    std::optional<Mesh> device_mesh;  // decoded positions, built when a ray generator aims at it
};

std::string geometry_pointer(size_t index) {
    return "/geometries/" + std::to_string(index);
}

bool vertex_active(const Vec3& p) {
    return !std::isnan(p[0]);
}

bool ray_valid(const Ray& ray) {
    bool nonzero = false;
    for (int axis = 0; axis < 3; ++axis) {
        if (!std::isfinite(ray.origin[axis]) || !std::isfinite(ray.direction[axis])) return false;
        nonzero = nonzero || ray.direction[axis] != 0.0f;
    }
    return nonzero && !std::isnan(ray.tmin) && !std::isnan(ray.tmax) && ray.tmin >= 0.0f &&
           ray.tmin <= ray.tmax;
}

class SceneBuilder {
  public:
    SceneBuilder(const model::Case& c, const fs::path& case_dir)
        : case_(c), case_dir_(case_dir), sources_(c.geometries.size()) {}

    Scene build() {
        // How many BLASes hold each geometry: the last one takes the encoded bytes instead of a copy.
        remaining_uses_.assign(case_.geometries.size(), 0);
        for (const auto& blas : case_.blases)
            for (const auto& name : blas.geometries)
                for (size_t g = 0; g < case_.geometries.size(); ++g)
                    if (case_.geometries[g].name == name) {
                        ++remaining_uses_[g];
                        break;
                    }
        Scene scene;
        scene.case_name = case_.name;
        scene.sbt = case_.sbt;
        for (size_t b = 0; b < case_.blases.size(); ++b) scene.blases.push_back(build_blas(b));
        build_tlas(scene);
        const Bounds world = world_bounds(scene);
        for (size_t r = 0; r < case_.ray_batches.size(); ++r)
            scene.batches.push_back(build_batch(r, scene, world));
        for (const Blas& blas : scene.blases) {
            for (const Geometry& geometry : blas.built.geometries) {
                if (geometry.is_triangles) {
                    scene.has_triangles = true;
                    scene.total_triangles += geometry.primitive_count;
                } else {
                    scene.has_aabbs = true;
                    scene.total_aabbs += geometry.primitive_count;
                }
            }
        }
        return scene;
    }

  private:
    const model::Case& case_;
    fs::path case_dir_;
    std::vector<std::optional<SourceGeometry>> sources_;
    std::map<std::string, Mesh> mesh_files_;  // resolved path + '\n' + mesh name
    std::vector<Bounds> blas_bounds_;
    std::vector<size_t> remaining_uses_;

    size_t find_geometry(const std::string& name, const std::string& pointer) const {
        for (size_t g = 0; g < case_.geometries.size(); ++g)
            if (case_.geometries[g].name == name) return g;
        throw SceneError{pointer, "no geometry is named '" + name + "'"};
    }

    Mesh triangle_source(size_t index, const model::TriangleGeometry& triangles) {
        const std::string pointer = geometry_pointer(index);
        if (const auto* inline_triangles = std::get_if<model::InlineTriangles>(&triangles.source)) {
            Mesh mesh{inline_triangles->positions, inline_triangles->indices};
            if (mesh.indices.empty()) {
                if (mesh.positions.size() % 3 != 0)
                    throw SceneError{pointer + "/positions", "without indices the position count (" +
                                                                 std::to_string(mesh.positions.size()) +
                                                                 ") must be a multiple of 3"};
                mesh.indices.resize(mesh.positions.size());
                for (size_t k = 0; k < mesh.indices.size(); ++k) mesh.indices[k] = static_cast<uint32_t>(k);
            }
            if (mesh.indices.size() % 3 != 0)
                throw SceneError{
                    pointer + "/indices",
                    "the index count (" + std::to_string(mesh.indices.size()) + ") must be a multiple of 3"};
            for (size_t k = 0; k < mesh.indices.size(); ++k)
                if (mesh.indices[k] >= mesh.positions.size())
                    throw SceneError{pointer + "/indices/" + std::to_string(k),
                                     "index " + std::to_string(mesh.indices[k]) +
                                         " addresses no position (there are " +
                                         std::to_string(mesh.positions.size()) + ")"};
            return mesh;
        }
        if (const auto* call = std::get_if<model::GeneratorCall>(&triangles.source))
            return generate_triangles(*call, pointer + "/generator");
        const auto& file = std::get<model::MeshFile>(triangles.source);
        const fs::path path = mesh_file_path(file, case_dir_);
        const std::string key = path.lexically_normal().string() + '\n' + file.mesh_name.value_or("");
        auto cached = mesh_files_.find(key);
        if (cached == mesh_files_.end())
            cached = mesh_files_.emplace(key, load_mesh_file(path, file.mesh_name, pointer + "/mesh", file.optional)).first;
        return cached->second;
    }

    SourceGeometry& source(size_t index) {
        if (sources_[index]) return *sources_[index];
        const model::Geometry& geometry = case_.geometries[index];
        const std::string pointer = geometry_pointer(index);
        SourceGeometry out;
        if (const auto* triangles = std::get_if<model::TriangleGeometry>(&geometry.data)) {
            out.is_triangles = true;
            out.mesh = triangle_source(index, *triangles);
            apply_order(triangles->order, triangles->order_seed, out.mesh);
            out.encoding = {triangles->vertex_format, triangles->vertex_stride, triangles->index_type,
                            triangles->transform, geometry.range, std::byte{triangles->padding_byte}};
            out.encoded = encode_triangles(out.mesh, out.encoding, pointer);
            out.bounds = mesh_bounds(out.mesh);
            if (triangles->transform) out.bounds = transform_bounds(out.bounds, *triangles->transform);
        } else {
            const auto& aabbs = std::get<model::AabbGeometry>(geometry.data);
            out.is_triangles = false;
            if (const auto* list = std::get_if<std::vector<model::Aabb>>(&aabbs.source))
                out.aabbs = *list;
            else
                out.aabbs =
                    generate_aabbs(std::get<model::GeneratorCall>(aabbs.source), pointer + "/generator");
            out.encoded = encode_aabbs(out.aabbs, aabbs.stride, aabbs.shape, geometry.range, pointer);
            out.encoded.aabbs.reports = primitive_reports(aabbs, out.encoded);
            out.bounds = aabb_bounds(out.aabbs);
        }
        out.encoded.name = geometry.name;
        out.encoded.flags = geometry.flags;
        sources_[index] = std::move(out);
        return *sources_[index];
    }

    Blas build_blas(size_t b) {
        const model::Blas& model_blas = case_.blases[b];
        const std::string pointer = "/blases/" + std::to_string(b);
        Blas blas;
        blas.name = model_blas.name;
        blas.build_flags = model_blas.build_flags;
        blas.compact = model_blas.compact;
        blas.serialize = model_blas.serialize;
        blas.ops = model_blas.ops;
        std::vector<size_t> members;
        Bounds bounds;
        for (size_t g = 0; g < model_blas.geometries.size(); ++g) {
            const size_t index =
                find_geometry(model_blas.geometries[g], pointer + "/geometries/" + std::to_string(g));
            members.push_back(index);
            SourceGeometry& src = source(index);
            if (remaining_uses_[index] > 0) --remaining_uses_[index];
            if (remaining_uses_[index] == 0)
                blas.built.geometries.push_back(std::move(src.encoded));
            else
                blas.built.geometries.push_back(src.encoded);
            bounds.add(src.bounds);
        }
        blas_bounds_.push_back(bounds);

        // Positions (or boxes) of every updated member as of the previous step.
        std::vector<std::vector<Vec3>> positions(members.size());
        std::vector<std::vector<model::Aabb>> boxes(members.size());
        std::vector<TriangleEncoding> encodings(members.size());  // with the geometry transform as of the step
        for (size_t m = 0; m < members.size() && !model_blas.updates.empty(); ++m) {
            positions[m] = sources_[members[m]]->mesh.positions;
            boxes[m] = sources_[members[m]]->aabbs;
            encodings[m] = sources_[members[m]]->encoding;
        }
        for (size_t k = 0; k < model_blas.updates.size(); ++k) {
            BlasState state = k == 0 ? blas.built : blas.updates.back();
            const std::string step_pointer = pointer + "/updates/" + std::to_string(k) + "/geometries/";
            const auto& changes = model_blas.updates[k].geometries;
            for (size_t u = 0; u < changes.size(); ++u) {
                const std::string change_pointer = step_pointer + std::to_string(u);
                size_t member = members.size();
                for (size_t m = 0; m < members.size(); ++m)
                    if (model_blas.geometries[m] == changes[u].geometry) member = m;
                if (member == members.size())
                    throw SceneError{
                        change_pointer + "/geometry",
                        "geometry '" + changes[u].geometry + "' is not part of BLAS '" + blas.name + "'"};
                const SourceGeometry& src = *sources_[members[member]];
                const auto step = static_cast<uint32_t>(k + 1);
                if (changes[u].transform) {
                    // VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03766/03767: an update keeps
                    // transformData null or non-null; its values may change.
                    if (!src.is_triangles || !src.encoding.transform)
                        throw SceneError{change_pointer + "/transform",
                                         "geometry '" + changes[u].geometry +
                                             "' has no geometry transform; an update can change its values, not "
                                             "add one"};
                    encodings[member].transform = *changes[u].transform;
                }
                const auto* listed = std::get_if<std::vector<Vec3>>(&changes[u].change);
                const bool moves = !listed || !listed->empty();  // none listed: a transform-only update
                if (src.is_triangles) {
                    if (moves) update_positions(src, changes[u].change, step, change_pointer, positions[member]);
                    state.geometries[member] =
                        encode_triangles(Mesh{positions[member], src.mesh.indices}, encodings[member],
                                         geometry_pointer(members[member]));
                } else {
                    if (moves) update_boxes(changes[u].change, step, change_pointer, boxes[member]);
                    const model::Geometry& geometry = case_.geometries[members[member]];
                    const auto& aabbs = std::get<model::AabbGeometry>(geometry.data);
                    state.geometries[member] =
                        encode_aabbs(boxes[member], aabbs.stride, aabbs.shape, geometry.range,
                                     geometry_pointer(members[member]));
                    state.geometries[member].aabbs.reports = primitive_reports(aabbs, state.geometries[member]);
                }
                state.geometries[member].name = case_.geometries[members[member]].name;
                state.geometries[member].flags = case_.geometries[members[member]].flags;
            }
            blas.updates.push_back(std::move(state));
        }
        blas.content_hash = hash_blas(blas);
        return blas;
    }

    static void update_positions(const SourceGeometry& src,
                                 const std::variant<std::vector<Vec3>, model::GeneratorCall>& change,
                                 uint32_t step, const std::string& pointer, std::vector<Vec3>& positions) {
        if (const auto* call = std::get_if<model::GeneratorCall>(&change)) {
            apply_deformation(*call, step, positions, pointer + "/deform");
            return;
        }
        const auto& replacement = std::get<std::vector<Vec3>>(change);
        if (replacement.size() != positions.size())
            throw SceneError{pointer + "/positions", "an update gives " + std::to_string(replacement.size()) +
                                                         " positions; the geometry has " +
                                                         std::to_string(positions.size())};
        // Updates may not turn primitives active or inactive (NaN in x); UNORM and SNORM have no NaN.
        if (!vertex_format_is_normalized(src.encoding.format)) {
            const auto& indices = src.mesh.indices;
            for (size_t t = 0; t < indices.size() / 3; ++t) {
                bool before = true, after = true;
                for (int k = 0; k < 3; ++k) {
                    before = before && vertex_active(positions[indices[3 * t + k]]);
                    after = after && vertex_active(replacement[indices[3 * t + k]]);
                }
                if (before != after)
                    throw SceneError{pointer + "/positions", "the update makes triangle " +
                                                                 std::to_string(t) +
                                                                 (after ? " active" : " inactive") +
                                                                 "; that needs a rebuild, not an update"};
            }
        }
        positions = replacement;
    }

    // AABB updates: inline positions are (min corner, max corner) pairs; deformations move each
    // box by the displacement of its centre.
    static void update_boxes(const std::variant<std::vector<Vec3>, model::GeneratorCall>& change,
                             uint32_t step, const std::string& pointer, std::vector<model::Aabb>& boxes) {
        if (const auto* call = std::get_if<model::GeneratorCall>(&change)) {
            std::vector<Vec3> centres(boxes.size());
            for (size_t n = 0; n < boxes.size(); ++n)
                for (int axis = 0; axis < 3; ++axis)
                    centres[n][axis] = static_cast<float>(
                        0.5 * (static_cast<double>(boxes[n].min_max[axis]) + boxes[n].min_max[axis + 3]));
            std::vector<Vec3> moved = centres;
            apply_deformation(*call, step, moved, pointer + "/deform");
            for (size_t n = 0; n < boxes.size(); ++n)
                for (int axis = 0; axis < 3; ++axis) {
                    const double delta = static_cast<double>(moved[n][axis]) - centres[n][axis];
                    boxes[n].min_max[axis] = static_cast<float>(boxes[n].min_max[axis] + delta);
                    boxes[n].min_max[axis + 3] = static_cast<float>(boxes[n].min_max[axis + 3] + delta);
                }
            return;
        }
        const auto& corners = std::get<std::vector<Vec3>>(change);
        if (corners.size() != 2 * boxes.size())
            throw SceneError{pointer + "/positions", "an AABB update gives " +
                                                         std::to_string(corners.size()) +
                                                         " positions; it needs two (min, max) per box, " +
                                                         std::to_string(2 * boxes.size())};
        for (size_t n = 0; n < boxes.size(); ++n) {
            const bool was_active = !std::isnan(boxes[n].min_max[0]);
            const bool is_active = !std::isnan(corners[2 * n][0]);
            if (was_active != is_active)
                throw SceneError{pointer + "/positions", "the update makes AABB " + std::to_string(n) +
                                                             (is_active ? " active" : " inactive") +
                                                             "; that needs a rebuild, not an update"};
            for (int axis = 0; axis < 3; ++axis) {
                boxes[n].min_max[axis] = corners[2 * n][axis];
                boxes[n].min_max[axis + 3] = corners[2 * n + 1][axis];
            }
        }
    }

    int32_t find_blas(const std::optional<std::string>& name, const std::string& pointer) const {
        if (!name) return -1;
        for (size_t b = 0; b < case_.blases.size(); ++b)
            if (case_.blases[b].name == *name) return static_cast<int32_t>(b);
        throw SceneError{pointer, "no BLAS is named '" + *name + "'"};
    }

    Instance make_instance(const model::Instance& model_instance, const std::string& pointer) const {
        Instance instance;
        instance.transform = model_instance.transform;
        instance.custom_index = model_instance.custom_index;
        instance.mask = model_instance.mask;
        instance.sbt_offset = model_instance.sbt_offset;
        instance.flags = model_instance.flags;
        instance.blas = find_blas(model_instance.blas, pointer + "/blas");
        return instance;
    }

    void build_tlas(Scene& scene) const {
        const model::Tlas& tlas = case_.tlas;
        scene.tlas.build_flags = tlas.build_flags;
        scene.tlas.frames_as_update = tlas.frames_as_update;
        scene.tlas.compact = tlas.compact;
        scene.tlas.serialize = tlas.serialize;
        scene.tlas.ops = tlas.ops;
        scene.tlas.primitive_offset = tlas.primitive_offset;
        scene.tlas.instances_written_late = tlas.instances_written_late;
        for (size_t i = 0; i < tlas.instances.size(); ++i) {
            const std::string pointer = "/tlas/instances/" + std::to_string(i);
            if (const auto* single = std::get_if<model::Instance>(&tlas.instances[i])) {
                scene.tlas.instances.push_back(make_instance(*single, pointer));
                continue;
            }
            const auto& generator = std::get<model::InstanceGenerator>(tlas.instances[i]);
            const Instance prototype = make_instance(generator.prototype, pointer);
            const auto transforms = generate_instance_transforms(generator.call, pointer + "/generator");
            scene.tlas.instances.reserve(scene.tlas.instances.size() + transforms.size());
            for (const auto& transform : transforms) {
                Instance instance = prototype;
                instance.transform = compose(transform, prototype.transform);
                scene.tlas.instances.push_back(instance);
            }
        }
        std::vector<model::Matrix3x4> transforms;
        transforms.reserve(scene.tlas.instances.size());
        for (const auto& instance : scene.tlas.instances) transforms.push_back(instance.transform);
        std::vector<Instance> current = scene.tlas.instances;  // the fields changes gave, kept by later frames
        for (size_t f = 0; f < tlas.frames.size(); ++f) {
            const std::string pointer = "/tlas/frames/" + std::to_string(f);
            if (tlas.frames[f].motion)
                apply_motion(*tlas.frames[f].motion, static_cast<uint32_t>(f + 1), transforms, pointer + "/motion");
            for (size_t c = 0; c < tlas.frames[f].changes.size(); ++c)
                apply_change(tlas.frames[f].changes[c], pointer + "/instances/" + std::to_string(c), current,
                             transforms);
            std::vector<Instance> frame = current;
            for (size_t i = 0; i < frame.size(); ++i) frame[i].transform = transforms[i];
            scene.tlas.frames.push_back(std::move(frame));
        }
    }

    // One instance change of a frame. A null reference cannot be given one (the loader refuses the
    // reverse): an update must keep each instance active or inactive.
    void apply_change(const model::InstanceChange& change, const std::string& pointer, std::vector<Instance>& current,
                      std::vector<model::Matrix3x4>& transforms) const {
        if (change.instance >= current.size())
            throw SceneError{pointer + "/instance", "instance " + std::to_string(change.instance) +
                                                        " does not exist: the TLAS has " +
                                                        std::to_string(current.size()) + " instances"};
        Instance& instance = current[change.instance];
        if (change.transform) transforms[change.instance] = *change.transform;
        if (change.custom_index) instance.custom_index = *change.custom_index;
        if (change.mask) instance.mask = *change.mask;
        if (change.sbt_offset) instance.sbt_offset = *change.sbt_offset;
        if (change.flags) instance.flags = *change.flags;
        if (change.blas) {
            if (instance.blas < 0)
                throw SceneError{pointer + "/blas", "instance " + std::to_string(change.instance) +
                                                        " is inactive (a null reference); a frame keeps it inactive"};
            instance.blas = find_blas(change.blas, pointer + "/blas");
        }
    }

    Bounds world_bounds(const Scene& scene) const {
        Bounds world;
        for (const Instance& instance : scene.tlas.instances)
            if (instance.blas >= 0)
                world.add(
                    transform_bounds(blas_bounds_[static_cast<size_t>(instance.blas)], instance.transform));
        if (world.empty())
            for (const Bounds& bounds : blas_bounds_) world.add(bounds);
        if (world.empty()) {
            world.add(-1, -1, -1);
            world.add(1, 1, 1);
        }
        return world;
    }

    // The case's launch size, where it gives one, replaces the batch's own layout.
    static void apply_launch(const model::Launch& launch, const std::string& pointer, RayBatch& batch) {
        batch.launch_command = launch.command;
        batch.null_tlas = launch.null_acceleration_structure;
        if (!launch.size) return;
        const auto [w, h, d] = *launch.size;
        const uint64_t product = uint64_t{w} * h * d;
        if (product != 0 && product != batch.rays.size())
            throw SceneError{pointer, "the launch size " + std::to_string(w) + " x " + std::to_string(h) +
                                          " x " + std::to_string(d) + " = " + std::to_string(product) +
                                          " work items, but the batch has " +
                                          std::to_string(batch.rays.size()) + " rays"};
        batch.launch_width = w;
        batch.launch_height = h;
        batch.launch_depth = d;
    }

    RayBatch build_batch(size_t r, const Scene& scene, const Bounds& world) {
        const model::RayBatch& model_batch = case_.ray_batches[r];
        const std::string pointer = "/ray_batches/" + std::to_string(r);
        RayBatch batch;
        batch.name = model_batch.name;
        batch.flags = model_batch.flags;
        batch.cull_mask = model_batch.cull_mask;
        batch.sbt_offset = model_batch.sbt_offset;
        batch.sbt_stride = model_batch.sbt_stride;
        batch.miss_index = model_batch.miss_index;
        batch.pipeline_flags = model_batch.pipeline_flags;
        if (const auto* list = std::get_if<std::vector<model::Ray>>(&model_batch.rays)) {
            batch.rays.reserve(list->size());
            for (size_t n = 0; n < list->size(); ++n) {
                const model::Ray& in = (*list)[n];
                Ray ray{{in.origin[0], in.origin[1], in.origin[2]},
                        in.tmin,
                        {in.direction[0], in.direction[1], in.direction[2]},
                        in.tmax};
                if (!ray_valid(ray))
                    throw SceneError{
                        pointer + "/rays/" + std::to_string(n),
                        "ray has a non-finite or zero direction, a non-finite origin, or tmin outside "
                        "[0, tmax] (undefined behaviour in Vulkan)"};
                batch.rays.push_back(ray);
            }
            batch.launch_width = static_cast<uint32_t>(batch.rays.size());
            batch.launch_height = 1;
        } else {
            const auto& call = std::get<model::GeneratorCall>(model_batch.rays);
            RayContext context;
            context.world_bounds = world;
            context.tmin = model_batch.tmin.value_or(0.0f);
            context.tmax = model_batch.tmax.value_or(1e30f);
            if (!(context.tmin >= 0.0f && context.tmin <= context.tmax))
                throw SceneError{pointer + "/tmin", "tmin must be in [0, tmax]"};
            if (call.kind.rfind("at_", 0) == 0) aim_at(call, pointer + "/generator", scene, context);
            GeneratedRays generated = generate_rays(call, context, pointer + "/generator");
            batch.rays = std::move(generated.rays);
            batch.launch_width = generated.width;
            batch.launch_height = generated.height;
            batch.inexact_targets = generated.inexact_targets;
        }
        apply_launch(model_batch.launch, pointer + "/launch/size", batch);
        assign_ray_arguments(model_batch, batch);
        batch.content_hash = hash_ray_batch(batch);
        return batch;
    }

    // Fills the target of an aimed ray generator: the device view of the geometry and the
    // transforms of the first instance (frame 0) whose BLAS holds it.
    void aim_at(const model::GeneratorCall& call, const std::string& pointer, const Scene& scene,
                RayContext& context) {
        if (case_.geometries.empty()) throw SceneError{pointer, "the case has no geometry to aim at"};
        const size_t index =
            call.target_geometry.empty() ? 0 : find_geometry(call.target_geometry, pointer + "/geometry");
        SourceGeometry& src = source(index);
        if (src.is_triangles) {
            if (!src.device_mesh) {
                Mesh device{src.mesh.positions, src.mesh.indices};
                for (Vec3& p : device.positions) p = quantize_position(src.encoding.format, p);
                src.device_mesh = std::move(device);
            }
            context.target_mesh = &*src.device_mesh;
            context.geometry_transform = src.encoding.transform;
        } else {
            context.target_aabbs = &src.aabbs;
        }
        const std::string& name = case_.geometries[index].name;
        for (const Instance& instance : scene.tlas.instances) {
            if (instance.blas < 0) continue;
            const auto& members = case_.blases[static_cast<size_t>(instance.blas)].geometries;
            if (std::find(members.begin(), members.end(), name) != members.end()) {
                context.instance_transform = instance.transform;
                break;
            }
        }
    }
};

}  // namespace

Scene build_scene(const model::Case& c, const std::filesystem::path& case_dir) {
    return SceneBuilder(c, case_dir).build();
}

}  // namespace asb::scene
