// The keys the loader accepts in each kind of object (the $defs of cases/schema.json), and the
// check that an object has no others.
#include <algorithm>

#include "model/case_loader.hpp"
#include "model/load_context.hpp"

namespace asb::model {

namespace {

// "$schema" lets editors find cases/schema.json; the loader only checks it is a string. Last, so
// that the "expected one of" lists read as they did before it.
constexpr std::string_view case_keys[] = {"name",    "description", "tags",   "tier",   "requires",
                                          "include", "geometries",  "blases", "tlas",   "ray_batches",
                                          "sbt",     "check",       "stress", "$schema"};
constexpr std::string_view include_file_keys[] = {"include", "geometries",  "blases",
                                                  "tlas",    "ray_batches", "$schema"};
constexpr std::string_view include_tlas_keys[] = {"instances"};
constexpr std::string_view triangle_geometry_keys[] = {
    "name",          "type",       "positions", "indices", "generator", "mesh",       "vertex_format",
    "vertex_stride", "index_type", "transform", "flags",   "order",     "order_seed", "range", "padding_byte"};
constexpr std::string_view aabb_geometry_keys[] = {"name",  "type",   "boxes", "generator", "shape",
                                                   "stride", "flags", "range", "reports"};
constexpr std::string_view procedural_report_keys[] = {"t", "hit_kind", "after_any_hit"};
constexpr std::string_view mesh_keys[] = {"path", "mesh", "optional"};
constexpr std::string_view triangle_range_keys[] = {"primitive_count", "primitive_offset", "first_vertex",
                                                    "transform_offset"};
constexpr std::string_view aabb_range_keys[] = {"primitive_count", "primitive_offset"};
constexpr std::string_view blas_keys[] = {"name",      "geometries", "build_flags",    "compact",
                                          "serialize", "updates",    "clone",          "create_generic",
                                          "geometry_pointers", "update_out_of_place", "shared_buffer"};
constexpr std::string_view update_step_keys[] = {"geometries"};
constexpr std::string_view geometry_update_keys[] = {"geometry", "positions", "deform", "transform"};
constexpr std::string_view tlas_keys[] = {"instances",        "build_flags",      "frames",         "frames_as_update",
                                          "compact",          "serialize",        "clone",          "create_generic",
                                          "instance_pointers", "primitive_offset", "shared_buffer",  "instances_written_late"};
constexpr std::string_view instance_keys[] = {"transform",  "custom_index", "mask",
                                              "sbt_offset", "flags",        "blas"};
constexpr std::string_view instance_generator_keys[] = {"generator",  "transform", "custom_index", "mask",
                                                        "sbt_offset", "flags",     "blas"};
constexpr std::string_view transform_parts_keys[] = {"translate", "rotate_degrees", "scale"};
constexpr std::string_view frame_keys[] = {"motion", "instances"};
constexpr std::string_view instance_change_keys[] = {"instance", "transform", "custom_index", "mask",
                                                     "sbt_offset", "flags",     "blas"};
constexpr std::string_view ray_batch_keys[] = {"name",       "rays",       "generator",      "tmin",
                                               "tmax",       "flags",      "cull_mask",      "sbt_offset",
                                               "sbt_stride", "miss_index", "pipeline_flags", "launch",
                                               "expect",     "per_ray",    "raw_arguments"};
constexpr std::string_view per_ray_keys[] = {"flags", "cull_mask", "sbt_offset", "sbt_stride", "miss_index", "seed"};
constexpr std::string_view launch_keys[] = {"command", "size", "acceleration_structure"};
constexpr std::string_view ray_keys[] = {"origin", "direction", "tmin", "tmax", "expect"};
constexpr std::string_view expectation_keys[] = {"outcome",   "t",         "t_tolerance",   "instance",
                                                 "custom_index", "geometry", "primitive", "hit_kind",
                                                 "any_hit_count", "miss_index", "barycentric_u",
                                                 "barycentric_v", "barycentric_tolerance"};
constexpr std::string_view sbt_keys[] = {"hit_groups", "miss_shaders"};
constexpr std::string_view hit_group_keys[] = {"closest_hit", "any_hit", "any_hit_action", "intersection"};
constexpr std::string_view check_keys[] = {"probes",     "apis",           "timed", "reference_sample",
                                           "tolerances", "isolated_timings", "regression_threshold",
                                           "query_readback", "any_hit_log_capacity"};
constexpr std::string_view tolerances_keys[] = {"k_pos", "t_abs", "bary_abs", "strict"};
constexpr std::string_view stress_keys[] = {"series", "x", "precision_ulps"};
constexpr std::string_view precision_keys[] = {"t", "barycentrics", "object_ray", "matrices"};
constexpr std::string_view binary_array_keys[] = {"file", "dtype", "shape", "sha256", "xxh3_128"};

constexpr ObjectKeys key_table[] = {
    {"case", case_keys},
    {"include_file", include_file_keys},
    {"include_tlas", include_tlas_keys},
    {"triangle_geometry", triangle_geometry_keys},
    {"aabb_geometry", aabb_geometry_keys},
    {"procedural_report", procedural_report_keys},
    {"mesh", mesh_keys},
    {"triangle_range", triangle_range_keys},
    {"aabb_range", aabb_range_keys},
    {"blas", blas_keys},
    {"update_step", update_step_keys},
    {"geometry_update", geometry_update_keys},
    {"tlas", tlas_keys},
    {"instance", instance_keys},
    {"instance_generator", instance_generator_keys},
    {"transform_parts", transform_parts_keys},
    {"frame", frame_keys},
    {"instance_change", instance_change_keys},
    {"ray_batch", ray_batch_keys},
    {"per_ray", per_ray_keys},
    {"launch", launch_keys},
    {"ray", ray_keys},
    {"expectation", expectation_keys},
    {"sbt", sbt_keys},
    {"hit_group", hit_group_keys},
    {"check", check_keys},
    {"tolerances", tolerances_keys},
    {"stress", stress_keys},
    {"precision_ulps", precision_keys},
    {"binary_array", binary_array_keys},
};

constexpr std::string_view generator_common_key_list[] = {"kind", "seed"};

std::span<const std::string_view> keys_of(std::string_view kind) {
    for (const auto& entry : key_table)
        if (entry.object_kind == kind) return entry.keys;
    return {};
}

bool contains(std::span<const std::string_view> list, std::string_view key) {
    return std::find(list.begin(), list.end(), key) != list.end();
}

// Why a key of a related kind of object is wrong here; "" for the usual suggestion.
std::string belongs_elsewhere(std::string_view kind, std::string_view key) {
    if (kind == "triangle_geometry" && contains(keys_of("aabb_geometry"), key))
        return " (it belongs to AABB geometry: add \"type\": \"aabbs\")";
    if (kind == "aabb_geometry" && contains(keys_of("triangle_geometry"), key))
        return " (it belongs to triangle geometry, and this geometry is \"aabbs\")";
    if (kind == "aabb_range" && contains(keys_of("triangle_range"), key))
        return " (it applies to triangle geometry only)";
    if (kind == "include_file" && contains(keys_of("case"), key))
        return " (an included file holds only include, geometries, blases, tlas.instances and ray_batches)";
    if (kind == "include_tlas" && contains(keys_of("tlas"), key))
        return " (an included file contributes only tlas.instances)";
    return "";
}

}  // namespace

bool load::check_object(const Value& v, std::string_view kind, std::string_view what) {
    return v.object(what, keys_of(kind),
                    [kind](std::string_view key) { return belongs_elsewhere(kind, key); });
}

std::span<const ObjectKeys> accepted_keys() {
    return key_table;
}

std::span<const std::string_view> generator_common_keys() {
    return generator_common_key_list;
}

bool generator_takes_target(GeneratorUse use, std::string_view kind) {
    return use == GeneratorUse::rays &&
           (kind == "at_primitives" || kind == "at_edges" || kind == "at_vertices");
}

}  // namespace asb::model
