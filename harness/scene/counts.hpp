// What a case asks for, counted from its model before any geometry is generated or read: the
// memory estimate (runner/memory_estimate.hpp) refuses a case that cannot fit from these counts,
// where generating its scene could already exhaust the machine (a 16k x 16k grid is 537 million
// triangles). Generators are counted exactly from their parameters; a mesh file, which is not read,
// is counted from its size (one triangle per mesh_file_bytes_per_triangle bytes, which
// overestimates every format the scene reads: binary glTF stores at least 12 bytes of indices
// per triangle plus its vertices, OBJ text more).
#pragma once

#include <cstdint>
#include <filesystem>

#include "model/case_model.hpp"

namespace asb::scene {

inline constexpr uint64_t mesh_file_bytes_per_triangle = 12;

struct CaseCounts {
    uint64_t triangles = 0, vertices = 0, aabbs = 0;  // of every geometry, once each
    uint64_t geometry_bytes = 0;       // the device's vertex, index and AABB buffers
    uint64_t blas_primitives = 0;      // summed over the BLASes (a geometry in two BLASes counts twice)
    uint64_t instances = 0;            // of the TLAS
    uint64_t rays = 0;                 // over every batch
    uint64_t mesh_file_bytes = 0;      // of the mesh files counted from their sizes
    uint64_t structure_copies = 0;     // BLASes compacted or serialized (each a second structure), or cloned
    uint64_t updated_blases = 0;       // BLASes with update steps (a rebuild beside each update)
};

CaseCounts count_case(const model::Case& c, const std::filesystem::path& case_dir);

}  // namespace asb::scene
