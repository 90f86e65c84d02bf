#include "scene/mesh_file.hpp"

#include "io/bounded_read.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "scene/assimp_reader.hpp"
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

// Parses an OBJ file, polygons triangulated; throws SceneError at `pointer + "/path"`.
void parse_obj(tinyobj::ObjReader& reader, const std::filesystem::path& path, const std::string& pointer) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = path.parent_path().string();
    if (!reader.ParseFromFile(path.string(), config))
        throw SceneError{pointer + "/path",
                         "cannot parse OBJ file '" + path.string() + "': " + reader.Error()};
}

Mesh load_obj(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
              const std::string& pointer) {
    tinyobj::ObjReader reader;
    parse_obj(reader, path, pointer);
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

std::string lower_extension(const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension;
}

// Only a regular file of bounded size is read (a folder, a FIFO, /dev/zero or a symlink loop is
// a mistake to report, never a file to wait on); absence is told apart, for optional meshes.
void check_input(const std::filesystem::path& path, const std::string& pointer, bool optional) {
    if (std::string why = io::input_file_problem(path); !why.empty()) {
        if (io::is_absent(why))
            throw SceneError{pointer + "/path", "mesh file '" + path.string() + "' does not exist", path.string(),
                             optional};
        throw SceneError{pointer + "/path", "mesh file '" + path.string() + "': " + why};
    }
}

std::string read_file(const std::filesystem::path& path, const std::string& pointer) {
    std::string bytes;
    if (std::string why = io::read_input_file(path, bytes); !why.empty())
        throw SceneError{pointer + "/path", "cannot read mesh file '" + path.string() + "': " + why};
    return bytes;
}

}  // namespace

std::filesystem::path mesh_file_path(const model::MeshFile& file, const std::filesystem::path& case_dir) {
    std::filesystem::path path(file.path);
    return path.is_relative() ? case_dir / path : path;
}

bool is_mesh_file_format(const std::filesystem::path& path) {
    const std::string extension = lower_extension(path);
    return extension == ".obj" || extension == ".gltf" || extension == ".glb" || assimp_reads(extension);
}

std::string mesh_file_formats() {
    return ".obj (tinyobjloader), .gltf and .glb (tinygltf), and through assimp every other format it reads "
           "(.ply, .stl, .fbx, .dae, .3ds, ...)";
}

Mesh load_mesh_file(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                    const std::string& pointer, bool optional) {
    check_input(path, pointer, optional);
    const std::string extension = lower_extension(path);
    Mesh mesh;
    if (extension == ".obj") {
        mesh = load_obj(path, mesh_name, pointer);
    } else if (extension == ".gltf" || extension == ".glb") {
        const std::string bytes = read_file(path, pointer);
        mesh = load_gltf(path, bytes, extension == ".glb", mesh_name, pointer);
    } else if (assimp_reads(extension)) {
        mesh = load_assimp(path, mesh_name, pointer);
    } else {
        throw SceneError{pointer + "/path", "mesh file '" + path.string() + "': unknown extension (expected " +
                                                mesh_file_formats() + ")"};
    }
    if (mesh.indices.empty())
        throw SceneError{pointer + "/path", "mesh file '" + path.string() + "' has no triangles" +
                                                (mesh_name ? " in '" + *mesh_name + "'" : std::string())};
    return mesh;
}

std::vector<std::string> mesh_file_part_names(const std::filesystem::path& path, const std::string& pointer) {
    check_input(path, pointer, false);
    const std::string extension = lower_extension(path);
    if (extension == ".gltf" || extension == ".glb")
        return gltf_mesh_names(path, read_file(path, pointer), extension == ".glb", pointer);
    if (extension != ".obj") {
        if (!assimp_reads(extension))
            throw SceneError{pointer + "/path", "mesh file '" + path.string() + "': unknown extension (expected " +
                                                    mesh_file_formats() + ")"};
        return assimp_mesh_names(path, pointer);
    }
    tinyobj::ObjReader reader;
    parse_obj(reader, path, pointer);
    std::vector<std::string> names;
    for (const auto& shape : reader.GetShapes())
        if (std::find(names.begin(), names.end(), shape.name) == names.end()) names.push_back(shape.name);
    return names;
}

}  // namespace asb::scene
