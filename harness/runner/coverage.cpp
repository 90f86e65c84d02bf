#include "runner/coverage.hpp"

#include <algorithm>
#include <set>
#include <variant>

#include "model/spec_widths.hpp"

namespace asb::runner {
namespace {

// The built-ins each stage's probe records (GLSL_EXT_ray_tracing, GL_EXT_ray_cull_mask).
const std::vector<std::string>& builtins_of(const std::string& stage) {
    static const std::vector<std::string> raygen{"gl_LaunchIDEXT", "gl_LaunchSizeEXT"};
    static const std::vector<std::string> miss{
        "gl_LaunchIDEXT", "gl_LaunchSizeEXT", "gl_WorldRayOriginEXT",  "gl_WorldRayDirectionEXT",
        "gl_RayTminEXT",  "gl_RayTmaxEXT",    "gl_IncomingRayFlagsEXT"};
    static const std::vector<std::string> intersection{"gl_LaunchIDEXT",
                                                       "gl_LaunchSizeEXT",
                                                       "gl_PrimitiveID",
                                                       "gl_InstanceID",
                                                       "gl_InstanceCustomIndexEXT",
                                                       "gl_GeometryIndexEXT",
                                                       "gl_WorldRayOriginEXT",
                                                       "gl_WorldRayDirectionEXT",
                                                       "gl_ObjectRayOriginEXT",
                                                       "gl_ObjectRayDirectionEXT",
                                                       "gl_RayTminEXT",
                                                       "gl_RayTmaxEXT",
                                                       "gl_IncomingRayFlagsEXT",
                                                       "gl_ObjectToWorldEXT",
                                                       "gl_WorldToObjectEXT",
                                                       "gl_ObjectToWorld3x4EXT",
                                                       "gl_WorldToObject3x4EXT"};
    static const std::vector<std::string> hit = [] {
        auto v = intersection;
        v.insert(v.end(), {"gl_HitTEXT", "gl_HitKindEXT", "hitAttributeEXT"});
        return v;
    }();
    if (stage == "raygen") return raygen;
    if (stage == "miss") return miss;
    if (stage == "intersection") return intersection;
    return hit;
}

const char* ray_flag_name(uint32_t bit) {
    switch (bit) {
        case model::ray_flag::opaque:
            return "opaque";
        case model::ray_flag::no_opaque:
            return "no_opaque";
        case model::ray_flag::terminate_on_first_hit:
            return "terminate_on_first_hit";
        case model::ray_flag::skip_closest_hit_shader:
            return "skip_closest_hit_shader";
        case model::ray_flag::cull_back_facing_triangles:
            return "cull_back_facing_triangles";
        case model::ray_flag::cull_front_facing_triangles:
            return "cull_front_facing_triangles";
        case model::ray_flag::cull_opaque:
            return "cull_opaque";
        case model::ray_flag::cull_no_opaque:
            return "cull_no_opaque";
        case model::ray_flag::skip_triangles:
            return "skip_triangles";
        case model::ray_flag::skip_aabbs:
            return "skip_aabbs";
    }
    return nullptr;
}

const char* vertex_format_name(model::VertexFormat f) {
    switch (f) {
        case model::VertexFormat::r32g32b32_sfloat:
            return "r32g32b32_sfloat";
        case model::VertexFormat::r32g32_sfloat:
            return "r32g32_sfloat";
        case model::VertexFormat::r16g16b16a16_sfloat:
            return "r16g16b16a16_sfloat";
        case model::VertexFormat::r16g16b16a16_snorm:
            return "r16g16b16a16_snorm";
        case model::VertexFormat::r16g16_sfloat:
            return "r16g16_sfloat";
        case model::VertexFormat::r16g16_snorm:
            return "r16g16_snorm";
        case model::VertexFormat::r32g32b32a32_sfloat:
            return "r32g32b32a32_sfloat";
        case model::VertexFormat::r16g16b16_sfloat:
            return "r16g16b16_sfloat";
        case model::VertexFormat::r16g16b16a16_unorm:
            return "r16g16b16a16_unorm";
        case model::VertexFormat::r16g16_unorm:
            return "r16g16_unorm";
        case model::VertexFormat::r8g8b8a8_unorm:
            return "r8g8b8a8_unorm";
        case model::VertexFormat::r8g8b8a8_snorm:
            return "r8g8b8a8_snorm";
        case model::VertexFormat::r8g8_unorm:
            return "r8g8_unorm";
        case model::VertexFormat::r8g8_snorm:
            return "r8g8_snorm";
        case model::VertexFormat::a2b10g10r10_unorm_pack32:
            return "a2b10g10r10_unorm_pack32";
    }
    return "unknown";
}

}  // namespace

std::vector<std::string> coverage_items(const model::Case& c, const probes::ProbeNeeds& needs,
                                        bool scene_has_aabbs) {
    std::set<std::string> items;
    bool closest_hit = false;
    for (const auto& h : c.sbt.hit_groups) closest_hit = closest_hit || h.closest_hit;
    std::vector<std::string> stages{"raygen", "miss"};
    if (closest_hit) stages.push_back("closest_hit");
    if (needs.any_hit) stages.push_back("any_hit");
    if (needs.intersection) stages.push_back("intersection");
    if (needs.builtins) {
        for (const auto& stage : stages)
            for (const auto& b : builtins_of(stage)) items.insert("builtin:" + b + "@" + stage);
        if (needs.cull_mask)
            for (const auto& stage : stages)
                if (stage != "raygen") items.insert("builtin:gl_CullMaskEXT@" + stage);
    }
    for (const auto& b : c.ray_batches) {
        const uint32_t flags = model::any_ray_flags(b.per_ray, b.flags);
        for (uint32_t bit = 1; bit <= model::ray_flag::skip_aabbs; bit <<= 1)
            if (flags & bit) items.insert(std::string("ray_flag:") + ray_flag_name(bit));
        if (b.pipeline_flags & model::pipeline_flag::skip_triangles)
            items.insert("pipeline_flag:skip_triangles");
        if (b.pipeline_flags & model::pipeline_flag::skip_aabbs) items.insert("pipeline_flag:skip_aabbs");
        if ((b.cull_mask & model::cull_mask_mask) != model::cull_mask_mask) items.insert("control:cull_mask");
        if (b.sbt_offset != 0) items.insert("control:sbt_record_offset");
        if (b.sbt_stride != 1) items.insert("control:sbt_record_stride");
        if (b.miss_index != 0) items.insert("control:miss_index");
        if (!b.per_ray.empty()) items.insert("control:per_ray_arguments");
        if (b.raw_arguments) items.insert("control:raw_arguments");
    }
    for (const auto& h : c.sbt.hit_groups) {
        if (!h.any_hit) continue;
        switch (h.any_hit_action) {
            case model::AnyHitAction::accept:
                items.insert("any_hit:accept");
                break;
            case model::AnyHitAction::ignore:
                items.insert("any_hit:ignoreIntersectionEXT");
                break;
            case model::AnyHitAction::terminate:
                items.insert("any_hit:terminateRayEXT");
                break;
            case model::AnyHitAction::ignore_even_primitives:
                items.insert("any_hit:ignore_even_primitives");
                break;
        }
    }
    if (needs.intersection) items.insert("procedural:reportIntersectionEXT");
    for (auto api : c.check.apis)
        items.insert("api:" + std::string(model::to_string(api)));
    // Position fetch in each place a case records it (probes/shader_variants.hpp, R9).
    if (needs.positions)
        for (auto api : c.check.apis) {
            if (model::is_ray_query(api)) {
                items.insert("position_fetch:" + std::string(model::to_string(api)));
                continue;
            }
            if (needs.any_hit) items.insert("position_fetch:any_hit");
            if (closest_hit) items.insert("position_fetch:closest_hit");
        }
    for (const auto& g : c.geometries) {
        if (g.flags & model::geometry_flag::opaque) items.insert("geometry_flag:opaque");
        if (g.flags & model::geometry_flag::no_duplicate_any_hit)
            items.insert("geometry_flag:no_duplicate_any_hit");
        if (g.range.primitive_offset) items.insert("range:primitive_offset");
        if (g.range.first_vertex) items.insert("range:first_vertex");
        if (g.range.transform_offset) items.insert("range:transform_offset");
        if (g.range.primitive_count) items.insert("range:primitive_count");
        if (const auto* t = std::get_if<model::TriangleGeometry>(&g.data)) {
            items.insert(std::string("vertex_format:") + vertex_format_name(t->vertex_format));
            items.insert(t->index_type == model::IndexType::none     ? "index_type:none"
                         : t->index_type == model::IndexType::uint16 ? "index_type:uint16"
                                                                     : "index_type:uint32");
            if (t->transform) items.insert("api:geometry_transform");
            if (t->vertex_stride) items.insert("api:vertex_stride");
        } else if (const auto* a = std::get_if<model::AabbGeometry>(&g.data); a && scene_has_aabbs) {
            items.insert(a->shape == model::AabbShape::box ? "aabb_shape:box" : "aabb_shape:sphere");
        }
    }
    for (const auto& b : c.blases) {
        if (b.compact) items.insert("api:compaction");
        if (!b.updates.empty()) items.insert("api:blas_update");
        if (b.serialize) items.insert("api:serialization");
        if (b.geometries.size() > 1) items.insert("api:several_geometries");
        if (b.build_flags & model::build_flag::prefer_fast_trace)
            items.insert("build_flag:prefer_fast_trace");
        if (b.build_flags & model::build_flag::prefer_fast_build)
            items.insert("build_flag:prefer_fast_build");
        if (b.build_flags & model::build_flag::low_memory) items.insert("build_flag:low_memory");
        if (b.build_flags & model::build_flag::allow_update) items.insert("build_flag:allow_update");
        if (b.build_flags & model::build_flag::allow_compaction) items.insert("build_flag:allow_compaction");
    }
    for (const auto& inst : c.tlas.instances) {
        const model::Instance& i = std::holds_alternative<model::Instance>(inst)
                                       ? std::get<model::Instance>(inst)
                                       : std::get<model::InstanceGenerator>(inst).prototype;
        if (!i.blas) items.insert("instance:null_reference");
        if ((i.mask & model::instance_mask_mask) != model::instance_mask_mask) items.insert("instance:mask");
        if (i.sbt_offset) items.insert("instance:sbt_offset");
        if (i.custom_index) items.insert("instance:custom_index");
        if (i.flags & model::instance_flag::triangle_facing_cull_disable)
            items.insert("instance_flag:facing_cull_disable");
        if (i.flags & model::instance_flag::triangle_flip_facing) items.insert("instance_flag:flip_facing");
        if (i.flags & model::instance_flag::force_opaque) items.insert("instance_flag:force_opaque");
        if (i.flags & model::instance_flag::force_no_opaque) items.insert("instance_flag:force_no_opaque");
        if (std::holds_alternative<model::InstanceGenerator>(inst)) items.insert("instance:generator");
    }
    if (!c.tlas.frames.empty())
        items.insert(c.tlas.frames_as_update ? "api:tlas_update" : "api:tlas_rebuild");
    return {items.begin(), items.end()};
}

}  // namespace asb::runner
