// Internal to the scene stage: the glTF part of load_mesh_file().
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/generators.hpp"

namespace asb::scene {

// `bytes` is the whole file; `binary` for .glb.
Mesh load_gltf(const std::filesystem::path& path, const std::string& bytes, bool binary,
               const std::optional<std::string>& mesh_name, const std::string& pointer);

// The names of the file's meshes, each once, in file order (glTF 1.0: the id where a mesh has no
// name; 2.0: "" for a mesh without one).
std::vector<std::string> gltf_mesh_names(const std::filesystem::path& path, const std::string& bytes, bool binary,
                                         const std::string& pointer);

}  // namespace asb::scene
