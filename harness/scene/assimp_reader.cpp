#include "scene/assimp_reader.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>

namespace asb::scene {
namespace {

// Polygons become triangles; nothing else is changed (no aiProcess_JoinIdenticalVertices: no
// welding, no aiProcess_ImproveCacheLocality or SortByPType: no reordering); point and line faces
// are skipped when the triangles are collected.
constexpr unsigned import_flags = aiProcess_Triangulate;

const aiScene* read_scene(Assimp::Importer& importer, const std::filesystem::path& path, const std::string& pointer) {
    const aiScene* scene = importer.ReadFile(path.string(), import_flags);
    if (scene == nullptr)
        throw SceneError{pointer + "/path",
                         "cannot read mesh file '" + path.string() + "' with assimp: " + importer.GetErrorString()};
    if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mRootNode == nullptr)
        throw SceneError{pointer + "/path", "mesh file '" + path.string() + "': assimp read an incomplete scene"};
    return scene;
}

bool is_identity(const aiMatrix4x4& m) {
    return m.IsIdentity();
}

class Collector {
  public:
    Collector(const aiScene& scene, const std::optional<std::string>& mesh_name) : scene_(scene), name_(mesh_name) {}

    void visit(const aiNode& node, const aiMatrix4x4& parent) {
        const aiMatrix4x4 world = parent * node.mTransformation;
        for (unsigned i = 0; i < node.mNumMeshes; ++i) add(*scene_.mMeshes[node.mMeshes[i]], world);
        for (unsigned i = 0; i < node.mNumChildren; ++i) visit(*node.mChildren[i], world);
    }
    bool found() const { return found_; }
    Mesh take() { return std::move(mesh_); }

  private:
    void add(const aiMesh& mesh, const aiMatrix4x4& world) {
        if (name_ && mesh.mName.C_Str() != *name_) return;
        found_ = true;
        const auto base = static_cast<uint32_t>(mesh_.positions.size());
        const bool identity = is_identity(world);
        for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
            const aiVector3D p = identity ? mesh.mVertices[v] : world * mesh.mVertices[v];
            mesh_.positions.push_back({static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
        }
        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices != 3) continue;  // a point or line left in a mixed mesh
            for (unsigned k = 0; k < 3; ++k) mesh_.indices.push_back(base + face.mIndices[k]);
        }
    }

    const aiScene& scene_;
    const std::optional<std::string>& name_;
    Mesh mesh_;
    bool found_ = false;
};

}  // namespace

bool assimp_reads(const std::string& extension) {
    static const Assimp::Importer importer;
    return !extension.empty() && importer.IsExtensionSupported(extension.c_str());
}

Mesh load_assimp(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                 const std::string& pointer) {
    Assimp::Importer importer;
    const aiScene* scene = read_scene(importer, path, pointer);
    Collector collector(*scene, mesh_name);
    collector.visit(*scene->mRootNode, aiMatrix4x4());
    if (!collector.found()) {
        std::string names;
        for (const auto& name : assimp_mesh_names(path, pointer)) names += (names.empty() ? "'" : ", '") + name + "'";
        throw SceneError{pointer + "/mesh", "mesh file '" + path.string() + "' has no mesh '" + *mesh_name +
                                                "' placed in its scene (meshes: " + names + ")"};
    }
    return collector.take();
}

std::vector<std::string> assimp_mesh_names(const std::filesystem::path& path, const std::string& pointer) {
    Assimp::Importer importer;
    const aiScene* scene = read_scene(importer, path, pointer);
    std::vector<std::string> names;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
        std::string name = scene->mMeshes[i]->mName.C_Str();
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(std::move(name));
    }
    return names;
}

}  // namespace asb::scene
