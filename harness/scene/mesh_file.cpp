#include "scene/mesh_file.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "scene/gltf_reader.hpp"

namespace asb::scene {
namespace {

// Renumbers the vertices of a triangle list in first-use order.
class MeshBuilder {
  public:
    explicit MeshBuilder(size_t source_vertices) : remap_(source_vertices, unused) {}
    void add_index(uint32_t source, const Vec3& position) {
        if (remap_[source] == unused) {
            remap_[source] = static_cast<uint32_t>(mesh_.positions.size());
            mesh_.positions.push_back(position);
        }
        mesh_.indices.push_back(remap_[source]);
    }
    Mesh take() { return std::move(mesh_); }

  private:
    static constexpr uint32_t unused = 0xFFFFFFFFu;
    std::vector<uint32_t> remap_;
    Mesh mesh_;
};

Mesh load_obj(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
              const std::string& pointer) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = path.parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path.string(), config))
        throw SceneError{pointer + "/path",
                         "cannot parse OBJ file '" + path.string() + "': " + reader.Error()};
    const auto& vertices = reader.GetAttrib().vertices;
    const size_t vertex_count = vertices.size() / 3;
    MeshBuilder builder(vertex_count);
    bool found = !mesh_name.has_value();
    for (const auto& shape : reader.GetShapes()) {
        if (mesh_name && shape.name != *mesh_name) continue;
        found = true;
        size_t offset = 0;
        for (const unsigned vertices_in_face : shape.mesh.num_face_vertices) {
            if (vertices_in_face == 3) {
                for (size_t k = 0; k < 3; ++k) {
                    const int index = shape.mesh.indices[offset + k].vertex_index;
                    if (index < 0 || static_cast<size_t>(index) >= vertex_count)
                        throw SceneError{pointer + "/path", "OBJ file '" + path.string() + "': face index " +
                                                                std::to_string(index) +
                                                                " addresses no vertex"};
                    const auto v = static_cast<size_t>(index);
                    builder.add_index(static_cast<uint32_t>(v),
                                      {vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]});
                }
            }
            offset += vertices_in_face;
        }
    }
    if (!found) {
        std::string names;
        for (const auto& shape : reader.GetShapes())
            names += (names.empty() ? "'" : ", '") + shape.name + "'";
        throw SceneError{pointer + "/mesh", "OBJ file '" + path.string() + "' has no shape '" + *mesh_name +
                                                "' (shapes: " + names + ")"};
    }
    return builder.take();
}

std::string read_file(const std::filesystem::path& path, const std::string& pointer) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError{pointer + "/path", "cannot open mesh file '" + path.string() + "'"};
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

Mesh load_mesh_file(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                    const std::string& pointer) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error))
        throw SceneError{pointer + "/path",
                         "mesh file '" + path.string() + "' does not exist or is not a file", path.string()};
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    Mesh mesh;
    if (extension == ".obj") {
        mesh = load_obj(path, mesh_name, pointer);
    } else if (extension == ".gltf" || extension == ".glb") {
        const std::string bytes = read_file(path, pointer);
        mesh = load_gltf(path, bytes, extension == ".glb", mesh_name, pointer);
    } else {
        throw SceneError{pointer + "/path", "mesh file '" + path.string() +
                                                "': unknown extension (expected .obj, .gltf or .glb)"};
    }
    if (mesh.indices.empty())
        throw SceneError{pointer + "/path", "mesh file '" + path.string() + "' has no triangles" +
                                                (mesh_name ? " in '" + *mesh_name + "'" : std::string())};
    return mesh;
}

}  // namespace asb::scene
