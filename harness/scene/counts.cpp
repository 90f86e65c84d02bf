#include "scene/counts.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <variant>

#include "scene/encoding.hpp"
#include "scene/generators.hpp"
#include "scene/mesh_file.hpp"

namespace asb::scene {
namespace {

struct GeometryCounts {
    uint64_t triangles = 0, vertices = 0, aabbs = 0;
};

// A generator's integer parameter with the table's default; 0 for a call the scene will refuse
// (an unknown kind, a parameter out of range), which then fails the case with its message.
uint64_t parameter(const model::GeneratorCall& call, model::GeneratorUse use, const char* name) {
    try {
        return GeneratorParams(call, use, {}).integer(name);
    } catch (const SceneError&) {
        return 0;
    }
}

// Exact counts of the triangle generators (scene/generators.hpp describes each).
GeometryCounts generated_triangles(const model::GeneratorCall& call) {
    constexpr auto use = model::GeneratorUse::triangles;
    GeometryCounts n;
    if (call.kind == "grid") {
        const uint64_t nx = parameter(call, use, "nx"), ny = parameter(call, use, "ny");
        n.triangles = 2 * nx * ny;
        n.vertices = (nx + 1) * (ny + 1);
    } else if (call.kind == "icosphere") {
        const uint64_t faces = 20ull << (2 * std::min<uint64_t>(parameter(call, use, "subdivisions"), 20));
        n.triangles = faces;
        n.vertices = faces / 2 + 2;
    } else if (call.kind == "soup") {
        n.triangles = parameter(call, use, "count");
        n.vertices = 3 * n.triangles;
    } else if (call.kind == "closed_fan") {
        n.triangles = parameter(call, use, "valence");
        n.vertices = n.triangles + 1;
    } else if (call.kind == "subdivided_square") {
        n.triangles = parameter(call, use, "triangles") & ~uint64_t{1};  // rounded down to even
        // The square's four corners and one vertex per insertion of two triangles.
        n.vertices = n.triangles >= 2 ? 4 + (n.triangles - 2) / 2 : 4;
    } else if (call.kind == "degenerate_mix") {
        n.triangles = 8 * parameter(call, use, "count");
        // Of each eight, the one with a repeated index has two positions, the others three.
        n.vertices = 23 * parameter(call, use, "count");
    }
    return n;
}

GeometryCounts triangles_of(const model::TriangleGeometry& t, const std::filesystem::path& case_dir,
                            CaseCounts& counts) {
    GeometryCounts n;
    if (const auto* inline_data = std::get_if<model::InlineTriangles>(&t.source)) {
        n.vertices = inline_data->positions.size();
        n.triangles = (inline_data->indices.empty() ? inline_data->positions.size() : inline_data->indices.size()) / 3;
    } else if (const auto* call = std::get_if<model::GeneratorCall>(&t.source)) {
        n = generated_triangles(*call);
    } else {
        const auto& file = std::get<model::MeshFile>(t.source);
        const std::filesystem::path path = mesh_file_path(file, case_dir);
        std::error_code error;
        const auto bytes = std::filesystem::is_regular_file(path, error) ? std::filesystem::file_size(path, error) : 0;
        if (!error) {
            counts.mesh_file_bytes += bytes;
            n.triangles = bytes / mesh_file_bytes_per_triangle;
            n.vertices = n.triangles;  // an OBJ soup's worst case would be 3 per triangle, but its text is larger too
        }
    }
    const uint64_t stride = t.vertex_stride ? t.vertex_stride : vertex_element_size(t.vertex_format);
    const uint64_t indices = index_size(t.index_type);
    // Without indices every triangle has its own three vertices.
    counts.geometry_bytes += indices ? n.vertices * stride + 3 * n.triangles * indices : 3 * n.triangles * stride;
    if (t.transform) counts.geometry_bytes += 48;
    return n;
}

GeometryCounts aabbs_of(const model::AabbGeometry& a, CaseCounts& counts) {
    GeometryCounts n;
    if (const auto* boxes = std::get_if<std::vector<model::Aabb>>(&a.source)) {
        n.aabbs = boxes->size();
    } else {
        const auto& call = std::get<model::GeneratorCall>(a.source);
        constexpr auto use = model::GeneratorUse::aabbs;
        n.aabbs = call.kind == "box_grid" ? parameter(call, use, "nx") * parameter(call, use, "ny")
                                          : parameter(call, use, "count");
    }
    counts.geometry_bytes += n.aabbs * std::max<uint64_t>(a.stride, 24);
    return n;
}

// Rays of a generated batch: the launch, the count, or one per target of the aimed kinds.
uint64_t generated_rays(const model::GeneratorCall& call, const std::map<std::string, GeometryCounts>& geometries,
                        const std::string& first_geometry) {
    constexpr auto use = model::GeneratorUse::rays;
    if (call.kind == "camera" || call.kind == "ortho_grid")
        return parameter(call, use, "width") * parameter(call, use, "height");
    if (const uint64_t count = parameter(call, use, "count")) return count;
    const auto target = geometries.find(call.target_geometry.empty() ? first_geometry : call.target_geometry);
    if (target == geometries.end()) return 0;
    const auto& g = target->second;
    if (call.kind == "at_vertices") return g.vertices * parameter(call, use, "points");
    if (call.kind == "at_edges") return 3 * g.triangles * parameter(call, use, "points");  // at most
    return g.triangles + g.aabbs;                         // at_primitives
}

}  // namespace

CaseCounts count_case(const model::Case& c, const std::filesystem::path& case_dir) {
    CaseCounts counts;
    std::map<std::string, GeometryCounts> geometries;
    for (const auto& g : c.geometries) {
        const GeometryCounts n = std::holds_alternative<model::TriangleGeometry>(g.data)
                                     ? triangles_of(std::get<model::TriangleGeometry>(g.data), case_dir, counts)
                                     : aabbs_of(std::get<model::AabbGeometry>(g.data), counts);
        counts.triangles += n.triangles;
        counts.vertices += n.vertices;
        counts.aabbs += n.aabbs;
        geometries[g.name] = n;
    }
    for (const auto& b : c.blases) {
        for (const auto& name : b.geometries) {
            const auto found = geometries.find(name);
            if (found != geometries.end()) counts.blas_primitives += found->second.triangles + found->second.aabbs;
        }
        counts.structure_copies += (b.compact ? 1 : 0) + (b.serialize ? 1 : 0) + (b.ops.clone ? 1 : 0);
        counts.updated_blases += b.updates.empty() ? 0 : 1;
    }
    for (const auto& entry : c.tlas.instances) {
        if (std::holds_alternative<model::Instance>(entry))
            ++counts.instances;
        else
            counts.instances +=
                parameter(std::get<model::InstanceGenerator>(entry).call, model::GeneratorUse::instances, "count");
    }
    const std::string first = c.geometries.empty() ? std::string() : c.geometries.front().name;
    for (const auto& batch : c.ray_batches) {
        if (const auto* rays = std::get_if<std::vector<model::Ray>>(&batch.rays))
            counts.rays += rays->size();
        else
            counts.rays += generated_rays(std::get<model::GeneratorCall>(batch.rays), geometries, first);
    }
    return counts;
}

}  // namespace asb::scene
