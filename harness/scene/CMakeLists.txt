# Scene stage: case model -> CPU geometry and rays as the exact bytes the device reads.
# tinygltf is compiled into gltf_reader.cpp (header-only use, without its stb image codecs), so
# only its header is needed, not Debian's libtinygltf.so (which pulls in libstb).
find_path(ASBENCH_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# Debian's libassimp-dev (5.2) reads the formats tinyobjloader and tinygltf do not (assimp_reader.cpp).
find_package(assimp REQUIRED)

add_library(asb_scene STATIC
  scene.cpp
  generators.cpp
  ray_generators.cpp
  ray_arguments.cpp
  encoding.cpp
  content_hash.cpp
  counts.cpp
  mesh_file.cpp
  gltf_reader.cpp
  assimp_reader.cpp
)
target_include_directories(asb_scene PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_include_directories(asb_scene SYSTEM PRIVATE ${ASBENCH_TINYGLTF_INCLUDE_DIR})
target_link_libraries(asb_scene
  PUBLIC asb_model asb_io
  PRIVATE assimp::assimp tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json)
# Generated values must be bit-identical on every machine: no fused multiply-add contraction.
target_compile_options(asb_scene PRIVATE -ffp-contract=off)
