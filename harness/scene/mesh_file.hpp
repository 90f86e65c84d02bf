// Triangle meshes from files: Wavefront OBJ (tinyobjloader, polygons triangulated), glTF 2.0
// .gltf/.glb (tinygltf) and glTF 1.0 .gltf (read directly). glTF node transforms of the
// default scene are baked into the positions; triangle strips and fans become lists; points and
// lines are skipped. Vertices are renumbered in first-use order, so unused ones are dropped.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "scene/generators.hpp"

namespace asb::scene {

// `mesh_name` picks OBJ shapes / glTF meshes of that name (all of them otherwise). Throws
// SceneError at `pointer + "/path"` for a missing or unparsable file, `pointer + "/mesh"` (the mesh-name key)
// for a name the file does not have.
Mesh load_mesh_file(const std::filesystem::path& path, const std::optional<std::string>& mesh_name,
                    const std::string& pointer);

}  // namespace asb::scene
