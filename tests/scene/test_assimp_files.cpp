// Mesh files read through assimp (PLY, STL, DAE, FBX, 3DS, ...): the importer's vertex bytes and
// indices kept, polygons triangulated, meshes picked by name; glTF compression named in errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "scene/mesh_file.hpp"
#include "scene/scene.hpp"

namespace asb::scene {
namespace {

namespace fs = std::filesystem;

const fs::path assimp_models = "/usr/share/assimp/models";

class Folder {
  public:
    Folder() : path_(fs::temp_directory_path() / ("asb_assimp_test_" + std::to_string(::getpid()))) {
        fs::create_directories(path_);
    }
    ~Folder() { fs::remove_all(path_); }
    fs::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path_ / name) << text;
        return path_ / name;
    }

  private:
    fs::path path_;
};

// Six vertices, one of them unused and one a copy of another; a triangle and a quad.
const std::string ply_text =
    "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.1 0.2 0.3\n1 0 0\n3 0 5 3\n4 0 1 2 3\n";

TEST(AssimpFiles, VerticesAndIndicesAsStored) {
    Folder folder;
    const Mesh mesh = load_mesh_file(folder.write("quad.ply", ply_text), std::nullopt, "/g");
    // Not welded (vertex 5 repeats vertex 1), not reordered, the unused vertex 4 kept, bit for bit.
    const std::vector<Vec3> expected = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.1f, 0.2f, 0.3f}, {1, 0, 0}};
    EXPECT_EQ(mesh.positions, expected);
    ASSERT_EQ(mesh.triangle_count(), 3u);
    EXPECT_EQ(std::vector<uint32_t>(mesh.indices.begin(), mesh.indices.begin() + 3), (std::vector<uint32_t>{0, 5, 3}));
    // The quad becomes two triangles over its own four corners.
    const std::set<uint32_t> quad(mesh.indices.begin() + 3, mesh.indices.end());
    EXPECT_EQ(quad, (std::set<uint32_t>{0, 1, 2, 3}));
}

TEST(AssimpFiles, FormatsOfTheTestModelsLoad) {
    if (!fs::exists(assimp_models)) GTEST_SKIP() << "assimp-testmodels is not installed";
    for (const char* file : {"PLY/Wuson.ply", "STL/Spider_ascii.stl", "STL/Spider_binary.stl", "Collada/duck.dae",
                             "FBX/cubes_with_names.fbx", "3DS/fels.3ds"}) {
        SCOPED_TRACE(file);
        const Mesh mesh = load_mesh_file(assimp_models / file, std::nullopt, "/geometries/0/mesh");
        EXPECT_GT(mesh.triangle_count(), 0u);
        for (const uint32_t index : mesh.indices) ASSERT_LT(index, mesh.positions.size());
        EXPECT_TRUE(is_mesh_file_format(assimp_models / file));
    }
    // The ASCII and binary spiders are the same triangles.
    const Mesh ascii = load_mesh_file(assimp_models / "STL/Spider_ascii.stl", std::nullopt, "/g");
    const Mesh binary = load_mesh_file(assimp_models / "STL/Spider_binary.stl", std::nullopt, "/g");
    EXPECT_EQ(ascii.triangle_count(), binary.triangle_count());
}

TEST(AssimpFiles, MeshesArePickedByName) {
    if (!fs::exists(assimp_models)) GTEST_SKIP() << "assimp-testmodels is not installed";
    const fs::path two = assimp_models / "STL/triangle_with_two_solids.stl";
    EXPECT_EQ(mesh_file_part_names(two, "/g"), (std::vector<std::string>{"testTriangle_1", "testTriangle_2"}));
    EXPECT_EQ(load_mesh_file(two, std::nullopt, "/g").triangle_count(), 2u);
    EXPECT_EQ(load_mesh_file(two, std::string("testTriangle_2"), "/g").triangle_count(), 1u);
    try {
        load_mesh_file(two, std::string("nothing"), "/geometries/3/mesh");
        ADD_FAILURE() << "no error for a mesh name the file lacks";
    } catch (const SceneError& error) {
        EXPECT_EQ(error.pointer, "/geometries/3/mesh/mesh");
        EXPECT_NE(error.message.find("testTriangle_1"), std::string::npos) << error.message;
    }
}

TEST(AssimpFiles, UnreadableAndUnknownFilesAreNamed) {
    Folder folder;
    for (const std::string name : {"broken.ply", "mesh.unknownformat"}) {
        SCOPED_TRACE(name);
        const fs::path path = folder.write(name, "not a mesh\n");
        try {
            load_mesh_file(path, std::nullopt, "/geometries/0/mesh");
            ADD_FAILURE() << "no error";
        } catch (const SceneError& error) {
            EXPECT_EQ(error.pointer, "/geometries/0/mesh/path");
            EXPECT_NE(error.message.find(path.string()), std::string::npos) << error.message;
        }
    }
    EXPECT_FALSE(is_mesh_file_format("mesh.unknownformat"));
}

TEST(AssimpFiles, CompressedGltfIsRefusedByTheExtensionsName) {
    Folder folder;
    for (const std::string extension : {"KHR_draco_mesh_compression", "EXT_meshopt_compression"}) {
        SCOPED_TRACE(extension);
        // As a compressing exporter writes it: the accessors have no (uncompressed) buffer view.
        const fs::path path = folder.write(
            "compressed.gltf", R"({"asset": {"version": "2.0"}, "extensionsUsed": [")" + extension +
                                   R"("], "extensionsRequired": [")" + extension +
                                   R"("], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
              "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}]})");
        try {
            load_mesh_file(path, std::nullopt, "/g");
            ADD_FAILURE() << "no error";
        } catch (const SceneError& error) {
            EXPECT_NE(error.message.find("unsupported extension " + extension), std::string::npos) << error.message;
        }
    }
}

}  // namespace
}  // namespace asb::scene
