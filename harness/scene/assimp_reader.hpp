// Internal to the scene stage: the assimp part of load_mesh_file(), for the formats that
// tinyobjloader and tinygltf do not read (PLY, STL, FBX, DAE, 3DS, ...).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/generators.hpp"

namespace asb::scene {

// Whether Debian's assimp reads files of this extension (".ply", lower case, with the dot).
bool assimp_reads(const std::string& extension);

// Every triangle of the meshes the file's node tree places (or of the meshes named `mesh_name`),
// as the importer stores them: its vertices in its order, unwelded and unused ones kept, its
// indices unchanged (each mesh's offset by the vertices before it); only polygons of more than
// three corners are triangulated, points and lines are skipped. A node transform other than the
// identity is applied to the positions of the meshes under it. Throws SceneError.
Mesh load_assimp(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                 const std::string& pointer);

// The names of the file's meshes, each once, in file order ("" where a mesh has none).
std::vector<std::string> assimp_mesh_names(const std::filesystem::path& path, const std::string& pointer);

}  // namespace asb::scene
