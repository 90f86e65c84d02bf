// Triangle meshes from files: Wavefront OBJ (tinyobjloader, polygons triangulated), glTF 2.0
// .gltf/.glb (tinygltf) and glTF 1.0 .gltf (read directly), and every other format Debian's assimp
// reads (PLY, STL, FBX, DAE, 3DS, ...: scene/assimp_reader.hpp). OBJ and glTF: node transforms of
// the default glTF scene are baked into the positions; triangle strips and fans become lists;
// points and lines are skipped; vertices are renumbered in first-use order, so unused ones are
// dropped. assimp: the importer's vertices and indices as it stores them (no welding, no
// reordering, unused vertices kept), polygons triangulated, non-identity node transforms applied.
// cases/README.md says the same for case authors.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/generators.hpp"

namespace asb::scene {

// `mesh_name` picks OBJ shapes / glTF meshes of that name (all of them otherwise). Throws
// SceneError at `pointer + "/path"` for a missing, non-regular, too large or unparsable file
// (missing_file and `optional` set when it is absent), `pointer + "/mesh"` (the mesh-name key) for a
// name the file does not have.
Mesh load_mesh_file(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                    const std::string& pointer, bool optional = false);

// Where a case's mesh file is: its path as written, relative paths against the case file's folder.
std::filesystem::path mesh_file_path(const model::MeshFile& file, const std::filesystem::path& case_dir);

// Whether load_mesh_file reads files of this name's extension, and the list of those it reads.
bool is_mesh_file_format(const std::filesystem::path& path);
std::string mesh_file_formats();

// The names of the file's meshes (OBJ shapes, glTF meshes, assimp meshes), each once, in file
// order; "" for a part without a name. Throws SceneError as load_mesh_file.
std::vector<std::string> mesh_file_part_names(const std::filesystem::path& path, const std::string& pointer);

}  // namespace asb::scene
