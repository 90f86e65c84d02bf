// Mesh files: OBJ, glTF 2.0 (.gltf, .glb) and glTF 1.0, path resolution and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "scene/mesh_file.hpp"
#include "scene/scene.hpp"
#include "scene_test_support.hpp"

namespace asb::scene {
namespace {

namespace fs = std::filesystem;
using testing::single_blas_case;
using testing::triangle_geometry;

const fs::path assimp_models = "/usr/share/assimp/models";

void expect_usable(const Mesh& mesh) {
    EXPECT_GT(mesh.triangle_count(), 0u);
    for (const uint32_t index : mesh.indices) ASSERT_LT(index, mesh.positions.size());
    const Bounds bounds = mesh_bounds(mesh);
    ASSERT_FALSE(bounds.empty());
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_TRUE(std::isfinite(bounds.min[axis]));
        EXPECT_TRUE(std::isfinite(bounds.max[axis]));
    }
    for (const auto& p : mesh.positions)
        for (const float c : p) ASSERT_TRUE(std::isfinite(c));
}

TEST(MeshFiles, AssimpTestModelsLoad) {
    for (const fs::path& file : {assimp_models / "OBJ/WusonOBJ.obj", assimp_models / "OBJ/spider.obj",
                                 assimp_models / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
                                 assimp_models / "glTF/CesiumMilkTruck/CesiumMilkTruck.gltf"}) {
        SCOPED_TRACE(file.string());
        expect_usable(load_mesh_file(file, std::nullopt, "/geometries/0/mesh"));
    }
}

TEST(MeshFiles, ThroughBuildSceneWithAbsoluteAndRelativePaths) {
    model::MeshFile absolute{(assimp_models / "OBJ/spider.obj").string(), std::nullopt};
    model::MeshFile relative{"OBJ/spider.obj", std::nullopt};
    const Scene a = build_scene(single_blas_case({triangle_geometry("m", absolute)}), "/nonexistent");
    const Scene b = build_scene(single_blas_case({triangle_geometry("m", relative)}), assimp_models);
    EXPECT_GT(a.total_triangles, 0u);
    EXPECT_EQ(a.total_triangles, b.total_triangles);
    EXPECT_EQ(a.blases[0].content_hash, b.blases[0].content_hash);
}

class TemporaryFolder {
  public:
    TemporaryFolder() : path_(fs::temp_directory_path() / ("asb_scene_test_" + std::to_string(::getpid()))) {
        fs::create_directories(path_);
    }
    ~TemporaryFolder() { fs::remove_all(path_); }
    const fs::path& path() const { return path_; }
    void write(const std::string& name, const std::string& text) const {
        std::ofstream(path_ / name) << text;
    }

  private:
    fs::path path_;
};

std::string base64(const std::vector<unsigned char>& bytes) {
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t chunk = (uint32_t(bytes[i]) << 16) |
                               (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                               (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
        out += alphabet[(chunk >> 18) & 63];
        out += alphabet[(chunk >> 12) & 63];
        out += i + 1 < bytes.size() ? alphabet[(chunk >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? alphabet[chunk & 63] : '=';
    }
    return out;
}

TEST(MeshFiles, GltfNodeTransformsAreBaked) {
    const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<unsigned char> buffer(sizeof positions);
    std::memcpy(buffer.data(), positions, sizeof positions);
    const std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"translation": [10, 0, 0], "children": [1]}, {"scale": [2, 2, 2], "mesh": 0}],
      "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                             base64(buffer) + R"("}]})";
    TemporaryFolder folder;
    folder.write("triangle.gltf", gltf);
    const Mesh mesh = load_mesh_file(folder.path() / "triangle.gltf", std::nullopt, "/g");
    ASSERT_EQ(mesh.triangle_count(), 1u);
    EXPECT_EQ(mesh.positions[mesh.indices[0]], (Vec3{10, 0, 0}));
    EXPECT_EQ(mesh.positions[mesh.indices[1]], (Vec3{12, 0, 0}));
    EXPECT_EQ(mesh.positions[mesh.indices[2]], (Vec3{10, 2, 0}));
    EXPECT_EQ(load_mesh_file(folder.path() / "triangle.gltf", std::string("tri"), "/g").triangle_count(), 1u);
    try {
        load_mesh_file(folder.path() / "triangle.gltf", std::string("nothing"), "/geometries/1/mesh");
        ADD_FAILURE() << "no error for a missing mesh name";
    } catch (const SceneError& error) {
        EXPECT_EQ(error.pointer, "/geometries/1/mesh/mesh");
        EXPECT_NE(error.message.find("tri"), std::string::npos);  // lists the meshes there are
    }
}

TEST(MeshFiles, ObjPolygonsAreTriangulatedAndShapesSelectable) {
    TemporaryFolder folder;
    folder.write("quad.obj",
                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\no quad\nf 1 2 3 4\no tri\nf 1 2 5\n");
    const Mesh all = load_mesh_file(folder.path() / "quad.obj", std::nullopt, "/g");
    EXPECT_EQ(all.triangle_count(), 3u);
    EXPECT_EQ(all.positions.size(), 5u);
    const Mesh quad = load_mesh_file(folder.path() / "quad.obj", std::string("quad"), "/g");
    EXPECT_EQ(quad.triangle_count(), 2u);
    EXPECT_EQ(quad.positions.size(), 4u);  // the unused vertex is dropped
}

TEST(MeshFiles, MissingOrBrokenFilesNameThePointerAndPath) {
    TemporaryFolder folder;
    folder.write("broken.gltf", "{ not json");
    folder.write("broken.glb", "glTF but too short");
    for (const std::string name : {"missing.obj", "missing.glb", "broken.gltf", "broken.glb"}) {
        SCOPED_TRACE(name);
        model::Case c = single_blas_case(
            {triangle_geometry("a", model::InlineTriangles{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {}}),
             triangle_geometry("b", model::InlineTriangles{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {}}),
             triangle_geometry("c", model::MeshFile{name, std::nullopt})});
        try {
            build_scene(c, folder.path());
            ADD_FAILURE() << "no error";
        } catch (const SceneError& error) {
            EXPECT_EQ(error.pointer, "/geometries/2/mesh/path");
            EXPECT_NE(error.message.find(name), std::string::npos) << error.message;
        }
    }
}

}  // namespace
}  // namespace asb::scene
