// Name tables shared by the case loader and the case writer (internal to the model stage).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <span>
#include <string>
#include <string_view>

#include "io/name_table.hpp"
#include "model/case_model.hpp"

namespace asb::model {

using io::NamedValue;
using io::name_of;

inline constexpr NamedValue tier_names[] = {{"quick", static_cast<uint32_t>(Tier::quick)},
                                            {"full", static_cast<uint32_t>(Tier::full)},
                                            {"stress", static_cast<uint32_t>(Tier::stress)},
                                            {"perf", static_cast<uint32_t>(Tier::perf)}};
inline constexpr NamedValue feature_names[] = {
    {"ray_tracing_pipeline", static_cast<uint32_t>(Feature::ray_tracing_pipeline)},
    {"ray_query", static_cast<uint32_t>(Feature::ray_query)},
    {"position_fetch", static_cast<uint32_t>(Feature::position_fetch)},
    {"ray_tracing_maintenance1", static_cast<uint32_t>(Feature::ray_tracing_maintenance1)},
    {"primitive_culling", static_cast<uint32_t>(Feature::primitive_culling)},
    {"host_commands", static_cast<uint32_t>(Feature::host_commands)},
    {"indirect_build", static_cast<uint32_t>(Feature::indirect_build)}};
inline constexpr NamedValue geometry_type_names[] = {{"triangles", 0}, {"aabbs", 1}};
inline constexpr NamedValue vertex_format_names[] = {
    {"r32g32b32_sfloat", static_cast<uint32_t>(VertexFormat::r32g32b32_sfloat)},
    {"r32g32_sfloat", static_cast<uint32_t>(VertexFormat::r32g32_sfloat)},
    {"r16g16b16a16_sfloat", static_cast<uint32_t>(VertexFormat::r16g16b16a16_sfloat)},
    {"r16g16b16a16_snorm", static_cast<uint32_t>(VertexFormat::r16g16b16a16_snorm)},
    {"r16g16_sfloat", static_cast<uint32_t>(VertexFormat::r16g16_sfloat)},
    {"r16g16_snorm", static_cast<uint32_t>(VertexFormat::r16g16_snorm)},
    {"r32g32b32a32_sfloat", static_cast<uint32_t>(VertexFormat::r32g32b32a32_sfloat)},
    {"r16g16b16_sfloat", static_cast<uint32_t>(VertexFormat::r16g16b16_sfloat)},
    {"r16g16b16a16_unorm", static_cast<uint32_t>(VertexFormat::r16g16b16a16_unorm)},
    {"r16g16_unorm", static_cast<uint32_t>(VertexFormat::r16g16_unorm)},
    {"r8g8b8a8_unorm", static_cast<uint32_t>(VertexFormat::r8g8b8a8_unorm)},
    {"r8g8b8a8_snorm", static_cast<uint32_t>(VertexFormat::r8g8b8a8_snorm)},
    {"r8g8_unorm", static_cast<uint32_t>(VertexFormat::r8g8_unorm)},
    {"r8g8_snorm", static_cast<uint32_t>(VertexFormat::r8g8_snorm)},
    {"a2b10g10r10_unorm_pack32", static_cast<uint32_t>(VertexFormat::a2b10g10r10_unorm_pack32)}};
inline constexpr NamedValue index_type_names[] = {{"uint16", static_cast<uint32_t>(IndexType::uint16)},
                                                  {"uint32", static_cast<uint32_t>(IndexType::uint32)},
                                                  {"none", static_cast<uint32_t>(IndexType::none)}};
inline constexpr NamedValue order_names[] = {
    {"as_generated", static_cast<uint32_t>(PrimitiveOrder::as_generated)},
    {"spatially_sorted", static_cast<uint32_t>(PrimitiveOrder::spatially_sorted)},
    {"shuffled", static_cast<uint32_t>(PrimitiveOrder::shuffled)}};
inline constexpr NamedValue shape_names[] = {{"box", static_cast<uint32_t>(AabbShape::box)},
                                             {"sphere", static_cast<uint32_t>(AabbShape::sphere)},
                                             {"reports", static_cast<uint32_t>(AabbShape::reports)}};
inline constexpr NamedValue geometry_flag_names[] = {
    {"opaque", geometry_flag::opaque}, {"no_duplicate_any_hit", geometry_flag::no_duplicate_any_hit}};
inline constexpr NamedValue build_flag_names[] = {{"allow_update", build_flag::allow_update},
                                                  {"allow_compaction", build_flag::allow_compaction},
                                                  {"prefer_fast_trace", build_flag::prefer_fast_trace},
                                                  {"prefer_fast_build", build_flag::prefer_fast_build},
                                                  {"low_memory", build_flag::low_memory},
                                                  {"allow_data_access", build_flag::allow_data_access}};
inline constexpr NamedValue instance_flag_names[] = {
    {"triangle_facing_cull_disable", instance_flag::triangle_facing_cull_disable},
    {"triangle_flip_facing", instance_flag::triangle_flip_facing},
    {"force_opaque", instance_flag::force_opaque},
    {"force_no_opaque", instance_flag::force_no_opaque}};
inline constexpr NamedValue ray_flag_names[] = {
    {"opaque", ray_flag::opaque},
    {"no_opaque", ray_flag::no_opaque},
    {"terminate_on_first_hit", ray_flag::terminate_on_first_hit},
    {"skip_closest_hit_shader", ray_flag::skip_closest_hit_shader},
    {"cull_back_facing_triangles", ray_flag::cull_back_facing_triangles},
    {"cull_front_facing_triangles", ray_flag::cull_front_facing_triangles},
    {"cull_opaque", ray_flag::cull_opaque},
    {"cull_no_opaque", ray_flag::cull_no_opaque},
    {"skip_triangles", ray_flag::skip_triangles},
    {"skip_aabbs", ray_flag::skip_aabbs}};
inline constexpr NamedValue pipeline_flag_names[] = {{"skip_triangles", pipeline_flag::skip_triangles},
                                                     {"skip_aabbs", pipeline_flag::skip_aabbs}};
inline constexpr NamedValue any_hit_action_names[] = {
    {"accept", static_cast<uint32_t>(AnyHitAction::accept)},
    {"ignore", static_cast<uint32_t>(AnyHitAction::ignore)},
    {"terminate", static_cast<uint32_t>(AnyHitAction::terminate)},
    {"ignore_even_primitives", static_cast<uint32_t>(AnyHitAction::ignore_even_primitives)}};
inline constexpr NamedValue launch_command_names[] = {
    {"trace_rays", static_cast<uint32_t>(LaunchCommand::trace_rays)},
    {"indirect", static_cast<uint32_t>(LaunchCommand::indirect)},
    {"indirect2", static_cast<uint32_t>(LaunchCommand::indirect2)}};
inline constexpr NamedValue probe_names[] = {{"hit", static_cast<uint32_t>(ProbeSet::hit)},
                                             {"builtins", static_cast<uint32_t>(ProbeSet::builtins)},
                                             {"any_hit_log", static_cast<uint32_t>(ProbeSet::any_hit_log)},
                                             {"positions", static_cast<uint32_t>(ProbeSet::positions)}};
inline constexpr NamedValue api_names[] = {{"pipeline", static_cast<uint32_t>(Api::pipeline)},
                                           {"ray_query", static_cast<uint32_t>(Api::ray_query)},
                                           {"ray_query@fragment", static_cast<uint32_t>(Api::ray_query_fragment)},
                                           {"ray_query@vertex", static_cast<uint32_t>(Api::ray_query_vertex)},
                                           {"ray_query@raygen", static_cast<uint32_t>(Api::ray_query_raygen)},
                                           {"ray_query@closest_hit", static_cast<uint32_t>(Api::ray_query_closest_hit)}};
inline constexpr NamedValue metric_names[] = {{"blas_build", static_cast<uint32_t>(Metric::blas_build)},
                                              {"tlas_build", static_cast<uint32_t>(Metric::tlas_build)},
                                              {"compaction", static_cast<uint32_t>(Metric::compaction)},
                                              {"update", static_cast<uint32_t>(Metric::update)},
                                              {"trace", static_cast<uint32_t>(Metric::trace)},
                                              {"serialization", static_cast<uint32_t>(Metric::serialization)},
                                              {"reference", static_cast<uint32_t>(Metric::reference)},
                                              {"copy", static_cast<uint32_t>(Metric::copy)}};

inline constexpr NamedValue structure_query_names[] = {
    {"compacted_size", static_cast<uint32_t>(StructureQuery::compacted_size)},
    {"serialization_size", static_cast<uint32_t>(StructureQuery::serialization_size)},
    {"size", static_cast<uint32_t>(StructureQuery::size)},
    {"serialization_bottom_level_pointers", static_cast<uint32_t>(StructureQuery::serialization_bottom_level_pointers)}};

struct VertexFormatInfo {
    VertexFormat format;
    std::string_view name;
    uint32_t size;            // bytes of one vertex
    uint32_t component_size;  // bytes of one component
    // Listed for VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR in the spec's
    // "Required Format Support": every device with acceleration structures has it.
    bool required;
};
inline constexpr VertexFormatInfo vertex_format_infos[] = {
    {VertexFormat::r32g32b32_sfloat, "r32g32b32_sfloat", 12, 4, true},
    {VertexFormat::r32g32_sfloat, "r32g32_sfloat", 8, 4, true},
    {VertexFormat::r16g16b16a16_sfloat, "r16g16b16a16_sfloat", 8, 2, true},
    {VertexFormat::r16g16b16a16_snorm, "r16g16b16a16_snorm", 8, 2, true},
    {VertexFormat::r16g16_sfloat, "r16g16_sfloat", 4, 2, true},
    {VertexFormat::r16g16_snorm, "r16g16_snorm", 4, 2, true},
    {VertexFormat::r32g32b32a32_sfloat, "r32g32b32a32_sfloat", 16, 4, false},
    {VertexFormat::r16g16b16_sfloat, "r16g16b16_sfloat", 6, 2, false},
    {VertexFormat::r16g16b16a16_unorm, "r16g16b16a16_unorm", 8, 2, false},
    {VertexFormat::r16g16_unorm, "r16g16_unorm", 4, 2, false},
    {VertexFormat::r8g8b8a8_unorm, "r8g8b8a8_unorm", 4, 1, false},
    {VertexFormat::r8g8b8a8_snorm, "r8g8b8a8_snorm", 4, 1, false},
    {VertexFormat::r8g8_unorm, "r8g8_unorm", 2, 1, false},
    {VertexFormat::r8g8_snorm, "r8g8_snorm", 2, 1, false},
    {VertexFormat::a2b10g10r10_unorm_pack32, "a2b10g10r10_unorm_pack32", 4, 4, false},  // one packed 32-bit word
};
inline const VertexFormatInfo& vertex_format_info(VertexFormat format) {
    for (const auto& info : vertex_format_infos)
        if (info.format == format) return info;
    return vertex_format_infos[0];
}

// translate * Rz * Ry * Rx * scale (rotations about X first, then Y, then Z), in double.
inline Matrix3x4 compose_transform(const std::array<double, 3>& translate,
                                   const std::array<double, 3>& degrees, const std::array<double, 3>& scale) {
    const double to_radians = std::numbers::pi / 180.0;
    const double cx = std::cos(degrees[0] * to_radians), sx = std::sin(degrees[0] * to_radians);
    const double cy = std::cos(degrees[1] * to_radians), sy = std::sin(degrees[1] * to_radians);
    const double cz = std::cos(degrees[2] * to_radians), sz = std::sin(degrees[2] * to_radians);
    const double rx[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
    const double ry[3][3] = {{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
    const double rz[3][3] = {{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}};
    double zy[3][3] = {}, r[3][3] = {};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) zy[i][j] += rz[i][k] * ry[k][j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += zy[i][k] * rx[k][j];
    Matrix3x4 m{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            m[static_cast<std::size_t>(i * 4 + j)] =
                static_cast<float>(r[i][j] * scale[static_cast<std::size_t>(j)]);
        m[static_cast<std::size_t>(i * 4 + 3)] = static_cast<float>(translate[static_cast<std::size_t>(i)]);
    }
    return m;
}

// Reads a whole file; returns "" on success, else why it could not.
std::string read_file_text(const std::filesystem::path& path, std::string& text);

}  // namespace asb::model
