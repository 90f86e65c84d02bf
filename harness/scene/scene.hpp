// The scene: concrete CPU geometry and rays, as the exact bytes the device is given.
// Built from a case model by build_scene(); read by the Vulkan stage (uploads the bytes) and,
// independently, by the reference (decodes the same bytes). No JSON, no Vulkan.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/digest.hpp"
#include "model/case_model.hpp"

namespace asb::scene {

using model::AabbShape;
using model::IndexType;
using model::Matrix3x4;
using model::VertexFormat;

// Bytes the device reads for a triangle geometry. Offsets are already applied the way
// VkAccelerationStructureBuildRangeInfoKHR says: the device reads from
// vertex_bytes / index_bytes / transform_bytes at the given offsets.
struct TriangleGeometry {
    VertexFormat vertex_format = VertexFormat::r32g32b32_sfloat;
    uint32_t vertex_stride = 12;
    uint32_t vertex_count = 0;  // maxVertex = vertex_count - 1 (0 when empty)
    std::vector<std::byte> vertex_bytes;
    IndexType index_type = IndexType::uint32;
    std::vector<std::byte> index_bytes;  // empty with IndexType::none
    std::vector<std::byte>
        transform_bytes;  // empty: no transformData; else holds a VkTransformMatrixKHR at transform_offset
};

struct AabbGeometry {
    uint32_t stride = 24;
    std::vector<std::byte> aabb_bytes;  // VkAabbPositionsKHR records, `stride` apart, from primitive_offset
    AabbShape shape = AabbShape::box;
    // AabbShape::reports: the reports of each built primitive (index = primitive id), or one list
    // that every primitive issues.
    std::vector<std::vector<model::ProceduralReport>> reports;
};


struct Geometry {
    std::string name;
    bool is_triangles = true;
    TriangleGeometry triangles;  // valid when is_triangles
    AabbGeometry aabbs;          // valid otherwise
    uint32_t flags = 0;          // model::geometry_flag bits
    // VkAccelerationStructureBuildRangeInfoKHR
    uint32_t primitive_count = 0;
    uint32_t primitive_offset = 0;
    uint32_t first_vertex = 0;
    uint32_t transform_offset = 0;
};

// The reports of the primitives `encoded` builds (model lists are per box of the data; the
// build starts at box primitive_offset / stride).
std::vector<std::vector<model::ProceduralReport>> primitive_reports(const model::AabbGeometry& a,
                                                                    const Geometry& encoded);

// The BLAS content after update step k: only vertex / AABB bytes (and transform values) change.
struct BlasState {
    std::vector<Geometry> geometries;
};

struct Blas {
    std::string name;
    uint32_t build_flags = 0;
    bool compact = false;
    bool serialize = false;
    model::StructureOps ops;
    BlasState built;                 // as first built
    std::vector<BlasState> updates;  // after each MODE_UPDATE step, in order
    io::Digest content_hash;         // of `built` and build flags: identical inputs share one build
};

// VkAccelerationStructureInstanceKHR, with the BLAS as an index (-1: null reference).
struct Instance {
    Matrix3x4 transform = model::identity_3x4;
    uint32_t custom_index = 0;  // low 24 bits used
    uint32_t mask = 0xFF;       // low 8 bits used
    uint32_t sbt_offset = 0;    // low 24 bits used
    uint32_t flags = 0;         // model::instance_flag bits, low 8 bits used
    int32_t blas = -1;
};

struct Tlas {
    uint32_t build_flags = 0;
    std::vector<Instance> instances;            // frame 0
    std::vector<std::vector<Instance>> frames;  // later frames, same count
    bool frames_as_update = false;
    bool compact = false;
    bool serialize = false;
    model::StructureOps ops;
    uint32_t primitive_offset = 0;  // of the instances in their buffer (the build range's primitiveOffset)
    bool instances_written_late = false;  // after the first build was recorded, before its submission
};

struct Ray {
    float origin[3];
    float tmin;
    float direction[3];
    float tmax;
};
static_assert(sizeof(Ray) == 32, "Ray is uploaded as-is (std430 vec4 pairs)");

// The traceRayEXT arguments of one ray, as the case gives them: in a raw batch
// (model::RayBatch::raw_arguments) with bits above their widths, which the device must ignore
// and the reference masks (model/spec_widths.hpp).
struct RayArguments {
    uint32_t flags = 0;
    uint32_t cull_mask = 0xFF;
    uint32_t sbt_offset = 0;
    uint32_t sbt_stride = 1;
    uint32_t miss_index = 0;
    bool operator==(const RayArguments&) const = default;
};
static_assert(sizeof(RayArguments) == 20, "uploaded as five words a ray (shaders/probe.rgen)");

struct RayBatch {
    std::string name;
    std::vector<Ray> rays;
    uint32_t launch_width = 0;  // launch size; width * height * depth == rays.size(), or one is 0
    uint32_t launch_height = 1;
    uint32_t launch_depth = 1;
    model::LaunchCommand launch_command = model::LaunchCommand::trace_rays;
    bool null_tlas = false;  // traced against a null acceleration-structure descriptor
    // A launch with a zero dimension traces nothing (its records stay as cleared).
    bool zero_sized() const { return launch_width == 0 || launch_height == 0 || launch_depth == 0; }
    uint32_t flags = 0;
    uint32_t cull_mask = 0xFF;
    uint32_t sbt_offset = 0;
    uint32_t sbt_stride = 1;
    uint32_t miss_index = 0;
    uint32_t pipeline_flags = 0;
    // Per-ray arguments (model "per_ray"): the distinct sets and each ray's index into them,
    // carried to the device in the ray buffer; both empty when every ray takes the batch's own.
    std::vector<RayArguments> argument_sets;
    std::vector<uint32_t> argument_of_ray;
    bool per_ray() const { return !argument_of_ray.empty(); }
    RayArguments batch_arguments() const { return {flags, cull_mask, sbt_offset, sbt_stride, miss_index}; }
    RayArguments arguments(size_t ray) const {
        return per_ray() ? argument_sets[argument_of_ray[ray]] : batch_arguments();
    }
    io::Digest content_hash;  // of the rays and the trace parameters
    // Aimed rays at the nearest fp32 point to an edge point, not exactly on the edge (generators.hpp).
    uint64_t inexact_targets = 0;
};

struct Scene {
    std::string case_name;
    std::vector<Blas> blases;
    Tlas tlas;
    std::vector<RayBatch> batches;
    model::ShaderBindingTable sbt;
    bool has_triangles = false;
    bool has_aabbs = false;
    uint64_t total_triangles = 0;
    uint64_t total_aabbs = 0;
};

// Thrown for content that is valid JSON but cannot be turned into a scene (a mesh file that
// is missing, a generator parameter out of range, ...). `pointer` is the JSON pointer of the
// case entry at fault.
struct SceneError {
    SceneError(std::string pointer_, std::string message_, std::string missing_file_ = {}, bool optional_ = false)
        : pointer(std::move(pointer_)),
          message(std::move(message_)),
          missing_file(std::move(missing_file_)),
          optional(optional_) {}
    std::string pointer;
    std::string message;
    std::string missing_file;  // set when the error is an input file that does not exist
    bool optional = false;     // that file is one the case marks optional (model::MeshFile::optional)
};

// The batch's per-ray arguments (model "per_ray", ray_arguments.cpp) for its rays.
void assign_ray_arguments(const model::RayBatch& model_batch, RayBatch& batch);

// Expands generators, reads mesh files (relative to case_dir), encodes vertex formats and
// lays out the device bytes. Throws SceneError.
Scene build_scene(const model::Case& c, const std::filesystem::path& case_dir);

}  // namespace asb::scene
