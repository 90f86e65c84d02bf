// Internal to the scene stage: the glTF part of load_mesh_file().
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "scene/generators.hpp"

namespace asb::scene {

// `bytes` is the whole file; `binary` for .glb.
Mesh load_gltf(const std::filesystem::path& path, const std::string& bytes, bool binary,
               const std::optional<std::string>& mesh_name, const std::string& pointer);

}  // namespace asb::scene
