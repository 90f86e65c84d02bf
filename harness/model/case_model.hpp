// The case model: what a case file says, as plain data. No JSON, no Vulkan.
// Produced by the loader (case_loader.hpp), consumed by the scene stage.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "model/launch.hpp"
#include "model/ray_arguments.hpp"
#include "model/expectation.hpp"
#include "model/precision.hpp"

namespace asb::model {

enum class Tier { quick, full, stress, perf };

// Device capabilities a case may require; a device lacking one skips the case.
enum class Feature {
    ray_tracing_pipeline,
    ray_query,
    position_fetch,
    ray_tracing_maintenance1,
    primitive_culling,
    host_commands,
    indirect_build,  // accelerationStructureIndirectBuild
};

// Numeric values equal the Vulkan enums' so no table is needed at the device seam,
// but nothing here depends on the Vulkan headers.
enum class VertexFormat : uint32_t {
    r32g32b32_sfloat = 106,
    r32g32_sfloat = 103,
    r16g16b16a16_sfloat = 97,
    r16g16b16a16_snorm = 92,
    r16g16_sfloat = 83,
    r16g16_snorm = 78,
    // Optional: a device supports each where vkGetPhysicalDeviceFormatProperties gives it
    // VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR (R7.2); the 4th component, and A2, unused.
    r32g32b32a32_sfloat = 109,
    r16g16b16_sfloat = 90,
    r16g16b16a16_unorm = 91,
    r16g16_unorm = 77,
    r8g8b8a8_unorm = 37,
    r8g8b8a8_snorm = 38,
    r8g8_unorm = 16,
    r8g8_snorm = 17,
    a2b10g10r10_unorm_pack32 = 64,
};
enum class IndexType : uint32_t { uint16 = 0, uint32 = 1, none = 1000165000 };

// Bit values as VkGeometryFlagBitsKHR.
namespace geometry_flag {
inline constexpr uint32_t opaque = 0x1;
inline constexpr uint32_t no_duplicate_any_hit = 0x2;
}  // namespace geometry_flag

// Bit values as VkBuildAccelerationStructureFlagBitsKHR.
namespace build_flag {
inline constexpr uint32_t allow_update = 0x1;
inline constexpr uint32_t allow_compaction = 0x2;
inline constexpr uint32_t prefer_fast_trace = 0x4;
inline constexpr uint32_t prefer_fast_build = 0x8;
inline constexpr uint32_t low_memory = 0x10;
inline constexpr uint32_t allow_data_access = 0x800;
}  // namespace build_flag

// Bit values as VkGeometryInstanceFlagBitsKHR.
namespace instance_flag {
inline constexpr uint32_t triangle_facing_cull_disable = 0x1;
inline constexpr uint32_t triangle_flip_facing = 0x2;
inline constexpr uint32_t force_opaque = 0x4;
inline constexpr uint32_t force_no_opaque = 0x8;
}  // namespace instance_flag

// Bit values as the SPIR-V / GLSL ray flags.
namespace ray_flag {
inline constexpr uint32_t opaque = 0x1;
inline constexpr uint32_t no_opaque = 0x2;
inline constexpr uint32_t terminate_on_first_hit = 0x4;
inline constexpr uint32_t skip_closest_hit_shader = 0x8;
inline constexpr uint32_t cull_back_facing_triangles = 0x10;
inline constexpr uint32_t cull_front_facing_triangles = 0x20;
inline constexpr uint32_t cull_opaque = 0x40;
inline constexpr uint32_t cull_no_opaque = 0x80;
inline constexpr uint32_t skip_triangles = 0x100;
inline constexpr uint32_t skip_aabbs = 0x200;
}  // namespace ray_flag

// Bit values as VkPipelineCreateFlagBits.
namespace pipeline_flag {
inline constexpr uint32_t skip_triangles = 0x1000;
inline constexpr uint32_t skip_aabbs = 0x2000;
}  // namespace pipeline_flag

// 3x4 row-major affine transform, as VkTransformMatrixKHR.
using Matrix3x4 = std::array<float, 12>;
inline constexpr Matrix3x4 identity_3x4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

using Vec3 = std::array<float, 3>;

// A procedural generator call: a kind ("grid", "icosphere", ...) and its named numeric
// parameters. The scene stage owns the list of kinds and checks the parameters; the loader
// checks them against the same table (scene/generators.hpp).
struct GeneratorCall {
    std::string kind;
    std::map<std::string, double> params;  // every parameter of the kind: the loader fills in defaults
    uint64_t seed = 1;
    // at_primitives / at_edges / at_vertices rays: the geometry aimed at (empty: the first
    // geometry of the case). Added by the model stage; the loader checks that it exists.
    std::string target_geometry;

    bool operator==(const GeneratorCall&) const = default;
};

struct InlineTriangles {
    std::vector<Vec3> positions;    // may hold NaN (written as "nan" in JSON) to make primitives inactive
    std::vector<uint32_t> indices;  // empty with index_type none

    bool operator==(const InlineTriangles&) const = default;
};
struct MeshFile {
    std::string path;  // as written; relative paths are resolved against the case file's folder
    std::optional<std::string> mesh_name;  // pick one mesh/shape of the file; all of them otherwise
    // A file another package installs (assimp-testmodels): absent, the case is skipped with the
    // reason (--require-all makes that a failure); otherwise absence fails the case.
    bool optional = false;

    bool operator==(const MeshFile&) const = default;
};
using TriangleSource = std::variant<InlineTriangles, GeneratorCall, MeshFile>;

// Triangle order applied by the scene after generation (perf cases must say which).
enum class PrimitiveOrder { as_generated, spatially_sorted, shuffled };

struct TriangleGeometry {
    TriangleSource source;
    VertexFormat vertex_format = VertexFormat::r32g32b32_sfloat;
    uint32_t vertex_stride = 0;  // 0: tightly packed for the format
    IndexType index_type = IndexType::uint32;
    std::optional<Matrix3x4> transform;  // geometry transform (transformData)
    PrimitiveOrder order = PrimitiveOrder::as_generated;
    uint64_t order_seed = 1;
    // The byte of every padding byte the device could read but must not use: range offsets,
    // first_vertex * stride before the positions, stride tails (scene/encoding.hpp).
    uint8_t padding_byte = 0x7f;

    bool operator==(const TriangleGeometry&) const = default;
};

// The procedural shape that the intersection probe reports inside each AABB; the reference
// computes the same shape. `reports`: no shape, the case's own list of reports per primitive.
enum class AabbShape { box, sphere, reports };

struct Aabb {
    std::array<float, 6> min_max;  // minX minY minZ maxX maxY maxZ; minX may be NaN (inactive)

    bool operator==(const Aabb&) const = default;
};
// Any-hit behaviour of a hit group, deterministic so the reference can follow it.
enum class AnyHitAction {
    accept,                  // record and accept
    ignore,                  // ignoreIntersectionEXT
    terminate,               // terminateRayEXT
    ignore_even_primitives,  // ignore when gl_PrimitiveID is even, accept otherwise
};

// What an AabbShape::reports intersection shader does with one report, in order: it calls
// reportIntersectionEXT(t, hit_kind); the hit group's any-hit (when it runs) then does
// after_any_hit, or the hit group's action when empty (accept, ignore or terminate only).
struct ProceduralReport {
    float t = 0;
    uint32_t hit_kind = 0;  // 0..255 (254 and 255 are what triangles report, but any may be reported)
    std::optional<AnyHitAction> after_any_hit;

    bool operator==(const ProceduralReport&) const = default;
};

struct AabbGeometry {
    std::variant<std::vector<Aabb>, GeneratorCall> source;
    AabbShape shape = AabbShape::box;
    uint32_t stride = 24;  // bytes between VkAabbPositionsKHR, a multiple of 8, >= 24
    // AabbShape::reports: the reports of each primitive, in primitive order, or one list that
    // every primitive issues.
    std::vector<std::vector<ProceduralReport>> reports;

    bool operator==(const AabbGeometry&) const = default;
};

// VkAccelerationStructureBuildRangeInfoKHR, with the primitive count optional (all of them).
struct RangeInfo {
    std::optional<uint32_t> primitive_count;
    uint32_t primitive_offset = 0;  // bytes
    uint32_t first_vertex = 0;
    uint32_t transform_offset = 0;  // bytes

    bool operator==(const RangeInfo&) const = default;
};

struct Geometry {
    std::string name;
    std::variant<TriangleGeometry, AabbGeometry> data;
    uint32_t flags = 0;  // geometry_flag bits
    RangeInfo range;

    bool operator==(const Geometry&) const = default;
};

// One MODE_UPDATE step of a BLAS: every listed geometry gets new positions.
struct GeometryUpdate {
    std::string geometry;  // a geometry of the BLAS
    // Either new inline positions (same count; none: unchanged, with a transform) or a deformation of
    // the built positions.
    std::variant<std::vector<Vec3>, GeneratorCall> change;
    // New values of the geometry transform (transformData), for a geometry that has one.
    std::optional<Matrix3x4> transform;

    bool operator==(const GeometryUpdate&) const = default;
};
struct UpdateStep {
    std::vector<GeometryUpdate> geometries;

    bool operator==(const UpdateStep&) const = default;
};

// Operations and build-input layouts of one structure beyond its build and compaction.
struct StructureOps {
    bool clone = false;           // a CLONE copy into a new structure, traced in its place
    bool create_generic = false;  // created as VK_ACCELERATION_STRUCTURE_TYPE_GENERIC_KHR
    // BLAS: geometries through ppGeometries; TLAS: instances through arrayOfPointers
    bool pointer_layout = false;
    bool update_out_of_place = false;  // BLAS updates into a second structure (source kept, traced)
    // placed at a non-zero, 256-aligned offset of one buffer that the case's structures share,
    // filled with garbage before any is created
    bool shared_buffer = false;

    bool operator==(const StructureOps&) const = default;
};

struct Blas {
    std::string name;
    std::vector<std::string> geometries;  // names of Geometry entries, in build order
    uint32_t build_flags = build_flag::prefer_fast_trace;
    bool compact = false;
    std::vector<UpdateStep> updates;
    bool serialize = false;  // serialization round trip where supported
    StructureOps ops;

    bool operator==(const Blas&) const = default;
};

struct Instance {
    Matrix3x4 transform = identity_3x4;
    uint32_t custom_index = 0;        // 24 bits
    uint32_t mask = 0xFF;             // 8 bits
    uint32_t sbt_offset = 0;          // 24 bits
    uint32_t flags = 0;               // instance_flag bits
    std::optional<std::string> blas;  // nullopt: null reference (inactive instance)

    bool operator==(const Instance&) const = default;
};

// Generated instances ("grid", "scatter"), each referring to one BLAS.
struct InstanceGenerator {
    GeneratorCall call;
    Instance prototype;  // blas, flags, mask, sbt offset; transform composed with the generated one

    bool operator==(const InstanceGenerator&) const = default;
};

// A frame's change of one instance: the fields given replace the previous frame's.
struct InstanceChange {
    uint32_t instance = 0;  // index into the TLAS's instances, generated ones counted
    std::optional<Matrix3x4> transform;
    std::optional<uint32_t> custom_index;
    std::optional<uint32_t> mask;
    std::optional<uint32_t> sbt_offset;
    std::optional<uint32_t> flags;
    std::optional<std::string> blas;  // another BLAS (an active instance stays active)

    bool operator==(const InstanceChange&) const = default;
};

// One TLAS frame after the first, applied as an update or a rebuild: a motion of every instance's
// transform, changes of single instances' fields (kept by later frames), or both.
struct TlasFrame {
    std::optional<GeneratorCall> motion;  // "orbit", "jitter", ... applied to every instance
    std::vector<InstanceChange> changes;  // after the motion

    bool operator==(const TlasFrame&) const = default;
};

struct Tlas {
    std::vector<std::variant<Instance, InstanceGenerator>> instances;
    uint32_t build_flags = build_flag::prefer_fast_trace;
    std::vector<TlasFrame> frames;
    bool frames_as_update = false;  // MODE_UPDATE (needs allow_update) rather than rebuilds
    bool compact = false;           // a compaction copy, traced beside the original
    // a serialization round trip, its header's BLAS handles checked; deserialized over BLASes that
    // were deserialized themselves, the handles patched, and traced
    bool serialize = false;
    StructureOps ops;
    uint32_t primitive_offset = 0;  // bytes before the instances (a multiple of 16), filled with zeros
    // The instance data written (host memcpy into mapped memory) after the first build was recorded,
    // before it was submitted; zeros (every instance inactive) when it was recorded.
    bool instances_written_late = false;

    bool operator==(const Tlas&) const = default;
};

struct Ray {
    Vec3 origin{};
    Vec3 direction{0, 0, -1};
    float tmin = 0.0f;
    float tmax = 1e30f;

    bool operator==(const Ray&) const = default;
};

struct RayBatch {
    std::string name;
    std::variant<std::vector<Ray>, GeneratorCall> rays;
    std::optional<float> tmin;  // overrides for generated rays
    std::optional<float> tmax;
    uint32_t flags = 0;  // ray_flag bits
    uint32_t cull_mask = 0xFF;
    uint32_t sbt_offset = 0;
    uint32_t sbt_stride = 1;
    uint32_t miss_index = 0;
    uint32_t pipeline_flags = 0;  // pipeline_flag bits of the pipeline this batch is traced with
    PerRayArguments per_ray;      // model/ray_arguments.hpp
    bool raw_arguments = false;   // values above their widths pass to the device unmasked
    Launch launch;                // model/launch.hpp
    BatchExpectations expect;     // stated expectations (model/expectation.hpp)

    bool operator==(const RayBatch&) const = default;
};

struct HitGroup {
    bool closest_hit = true;
    bool any_hit = false;
    AnyHitAction any_hit_action = AnyHitAction::accept;
    bool intersection = false;  // needed for AABB geometry reached through this group

    bool operator==(const HitGroup&) const = default;
};

struct ShaderBindingTable {
    std::vector<HitGroup> hit_groups{HitGroup{}};
    uint32_t miss_shaders = 1;

    bool operator==(const ShaderBindingTable&) const = default;
};

// What the probes record per ray.
enum class ProbeSet {
    hit,          // hit/miss, t, primitive, instance, custom index, geometry index, hit kind
    builtins,     // every built-in in every stage that runs
    any_hit_log,  // per-ray log of any-hit and intersection invocations
    positions,    // fetched vertex positions of triangle hits (VK_KHR_ray_tracing_position_fetch)
};

// `ray_query` is the compute-shader probe; the others run the same query loop in another stage.
enum class Api {
    pipeline,
    ray_query,
    ray_query_fragment,
    ray_query_vertex,
    ray_query_raygen,
    ray_query_closest_hit,
};
inline constexpr bool is_ray_query(Api a) { return a != Api::pipeline; }
// As the case names it: "pipeline", "ray_query", "ray_query@fragment", ...
std::string_view to_string(Api api);

enum class Metric { blas_build, tlas_build, compaction, update, trace, serialization, reference, copy };
// The acceleration-structure property queries (VkQueryType) check.query_readback reads back.
enum class StructureQuery { compacted_size, serialization_size, size, serialization_bottom_level_pointers };

struct Tolerances {
    std::optional<double> k_pos;     // T_pos multiplier (64 strict .. 256 lenient)
    std::optional<double> t_abs;     // absolute floor on T_t
    std::optional<double> bary_abs;  // absolute floor on T_bary
    bool strict = false;             // watertightness and SHOULD rules fail instead of warn

    bool operator==(const Tolerances&) const = default;
};

struct Check {
    std::vector<ProbeSet> probes{ProbeSet::hit};
    std::vector<Api> apis{Api::pipeline};
    std::vector<Metric> timed;                 // empty: nothing is timed beyond one measurement of each step
    std::optional<uint32_t> reference_sample;  // check a seeded sample of this many rays
    // Entries of each ray's any-hit / intersection log (the any_hit_log probe); unset: 16.
    std::optional<uint32_t> any_hit_log_capacity;
    Tolerances tolerances;
    // Beside each steady-state timing, the isolated figure: one operation after the device idled.
    bool isolated_timings = false;
    // Overrides the device class's regression threshold (relative shift) for this case's timings.
    std::optional<double> regression_threshold;
    // Each query read through vkGetQueryPoolResults and vkCmdCopyQueryPoolResults in every mode
    // (runner/step_queries.cpp): on the structures the build made (no compaction, serialization or
    // clone replaced them), compacted_size on those built with allow_compaction.
    std::vector<StructureQuery> query_readback;

    bool operator==(const Check&) const = default;
};

// A stress case is one point of a series (e.g. series "offset_baked", x = 1e5): the runner
// reports its error statistics and violation counts as metrics "stress:<series>/<what>:<x>",
// which the report plots against x.
struct StressPoint {
    std::string series;
    double x = 0;
    // The series' precision class (model/precision.hpp): fields judged in ulps, a SHOULD.
    PrecisionThresholds precision_ulps;
    bool operator==(const StressPoint&) const = default;
};

struct Case {
    std::string file;  // the path it was loaded from
    std::string name;
    std::string description;
    std::vector<std::string> tags;
    Tier tier = Tier::quick;
    std::vector<Feature> requires_features;
    std::vector<Geometry> geometries;
    std::vector<Blas> blases;
    Tlas tlas;
    std::vector<RayBatch> ray_batches;
    ShaderBindingTable sbt;
    Check check;
    std::optional<StressPoint> stress;
    // The loader's warnings, formatted: what check.probes cannot observe (not written back).
    std::vector<std::string> load_warnings;

    bool operator==(const Case&) const = default;
};

std::string_view to_string(Tier);
std::string_view to_string(Feature);

}  // namespace asb::model
