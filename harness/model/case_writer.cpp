#include "model/case_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <type_traits>

#include "model/generator_specs.hpp"
#include "model/load_tables.hpp"

namespace asb::model {
namespace {

// A tiny pretty printer: objects one member per line, arrays of scalars on one line.
class Writer {
  public:
    std::string take() { return std::move(out_); }

    void begin_object() {
        before_value();
        out_ += '{';
        stack_.push_back(Level{true, true, false});
    }
    void end_object() { end('}'); }
    void begin_array(bool inline_elements) {
        before_value();
        out_ += '[';
        stack_.push_back(Level{false, true, inline_elements});
    }
    void end_array() { end(']'); }

    void key(std::string_view name) {
        Level& level = stack_.back();
        if (!level.first) out_ += ',';
        level.first = false;
        newline(stack_.size());
        string_literal(name);
        out_ += ": ";
        pending_key_ = true;
    }

    void string(std::string_view s) {
        before_value();
        string_literal(s);
    }
    void boolean(bool b) {
        before_value();
        out_ += b ? "true" : "false";
    }
    void null() {
        before_value();
        out_ += "null";
    }
    void unsigned_number(uint64_t x) {
        before_value();
        out_ += std::to_string(x);
    }
    void number(float x) {
        before_value();
        if (std::isnan(x)) {
            out_ += "\"nan\"";
            return;
        }
        if (std::isinf(x)) {
            out_ += x > 0 ? "\"inf\"" : "\"-inf\"";
            return;
        }
        char buffer[64];
        const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
        out_.append(buffer, result.ptr);
    }
    void number(double x) {
        before_value();
        char buffer[64];
        const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
        out_.append(buffer, result.ptr);
    }

    // Helpers.
    void member(std::string_view name, std::string_view value) {
        key(name);
        string(value);
    }
    void member(std::string_view name, bool value) {
        key(name);
        boolean(value);
    }
    void member_u(std::string_view name, uint64_t value) {
        key(name);
        unsigned_number(value);
    }
    void member_f(std::string_view name, float value) {
        key(name);
        number(value);
    }

  private:
    struct Level {
        bool is_object;
        bool first;
        bool inline_elements;
    };

    void newline(std::size_t depth) {
        out_ += '\n';
        out_.append(depth * 2, ' ');
    }

    void before_value() {
        if (pending_key_) {
            pending_key_ = false;
            return;
        }
        if (stack_.empty()) return;
        Level& level = stack_.back();
        if (!level.first) out_ += level.inline_elements ? ", " : ",";
        if (!level.inline_elements) newline(stack_.size());
        level.first = false;
    }

    void end(char close) {
        const Level level = stack_.back();
        stack_.pop_back();
        if (!level.first && !level.inline_elements) newline(stack_.size());
        out_ += close;
    }

    void string_literal(std::string_view s) {
        out_ += '"';
        for (char c : s) {
            const auto u = static_cast<unsigned char>(c);
            if (c == '"' || c == '\\') {
                out_ += '\\';
                out_ += c;
            } else if (u < 0x20) {
                char buffer[8];
                std::snprintf(buffer, sizeof buffer, "\\u%04x", u);
                out_ += buffer;
            } else {
                out_ += c;
            }
        }
        out_ += '"';
    }

    std::string out_;
    std::vector<Level> stack_;
    bool pending_key_ = false;
};

void write_names(Writer& w, std::span<const NamedValue> table, uint32_t bits) {
    w.begin_array(true);
    for (const auto& entry : table)
        if (bits & entry.value) w.string(entry.name);
    w.end_array();
}

void write_name_list(Writer& w, std::string_view key, std::span<const NamedValue> table, uint32_t bits) {
    w.key(key);
    write_names(w, table, bits);
}

template <class Enum>
void write_enum_list(Writer& w, std::string_view key, std::span<const NamedValue> table,
                     const std::vector<Enum>& values) {
    w.key(key);
    w.begin_array(true);
    for (auto v : values) w.string(name_of(table, static_cast<uint32_t>(v)));
    w.end_array();
}

void write_per_ray(Writer& w, const PerRayArguments& p) {
    w.key("per_ray");
    w.begin_object();
    if (!p.flags.empty()) {
        w.key("flags");
        w.begin_array(false);
        for (const uint32_t bits : p.flags) write_names(w, ray_flag_names, bits);
        w.end_array();
    }
    const std::pair<std::string_view, const std::vector<uint32_t>*> lists[] = {
        {"cull_mask", &p.cull_mask}, {"sbt_offset", &p.sbt_offset}, {"sbt_stride", &p.sbt_stride},
        {"miss_index", &p.miss_index}};
    for (const auto& [key, list] : lists) {
        if (list->empty()) continue;
        w.key(key);
        w.begin_array(true);
        for (const uint32_t v : *list) w.unsigned_number(v);
        w.end_array();
    }
    if (p.seed) w.member_u("seed", *p.seed);
    w.end_object();
}

void write_vec3(Writer& w, const Vec3& v) {
    w.begin_array(true);
    for (float x : v) w.number(x);
    w.end_array();
}

void write_positions(Writer& w, std::string_view key, const std::vector<Vec3>& positions) {
    w.key(key);
    w.begin_array(false);
    for (const auto& p : positions) write_vec3(w, p);
    w.end_array();
}

void write_matrix(Writer& w, std::string_view key, const Matrix3x4& m) {
    w.key(key);
    w.begin_array(false);
    for (int row = 0; row < 3; ++row) {
        w.begin_array(true);
        for (int col = 0; col < 4; ++col) w.number(m[static_cast<std::size_t>(row * 4 + col)]);
        w.end_array();
    }
    w.end_array();
}

void write_generator(Writer& w, std::string_view key, const GeneratorCall& call) {
    w.key(key);
    w.begin_object();
    w.member("kind", call.kind);
    w.member_u("seed", call.seed);
    if (!call.target_geometry.empty()) w.member("geometry", call.target_geometry);
    for (const auto& [name, value] : call.params) {
        w.key(name);
        w.number(value);
    }
    w.end_object();
}

void write_range(Writer& w, const RangeInfo& r, bool triangles) {
    const bool any = r.primitive_count || r.primitive_offset || r.first_vertex || r.transform_offset;
    if (!any) return;
    w.key("range");
    w.begin_object();
    if (r.primitive_count) w.member_u("primitive_count", *r.primitive_count);
    if (r.primitive_offset) w.member_u("primitive_offset", r.primitive_offset);
    if (triangles && r.first_vertex) w.member_u("first_vertex", r.first_vertex);
    if (triangles && r.transform_offset) w.member_u("transform_offset", r.transform_offset);
    w.end_object();
}

void write_geometry(Writer& w, const Geometry& g) {
    w.begin_object();
    w.member("name", g.name);
    if (const auto* t = std::get_if<TriangleGeometry>(&g.data)) {
        w.member("type", std::string_view("triangles"));
        if (const auto* data = std::get_if<InlineTriangles>(&t->source)) {
            write_positions(w, "positions", data->positions);
            if (t->index_type != IndexType::none) {
                w.key("indices");
                w.begin_array(true);
                for (auto index : data->indices) w.unsigned_number(index);
                w.end_array();
            }
        } else if (const auto* call = std::get_if<GeneratorCall>(&t->source)) {
            write_generator(w, "generator", *call);
        } else {
            const auto& mesh = std::get<MeshFile>(t->source);
            w.key("mesh");
            w.begin_object();
            w.member("path", mesh.path);
            if (mesh.mesh_name) w.member("mesh", *mesh.mesh_name);
            if (mesh.optional) {
                w.key("optional");
                w.boolean(true);
            }
            w.end_object();
        }
        w.member("vertex_format", name_of(vertex_format_names, static_cast<uint32_t>(t->vertex_format)));
        if (t->vertex_stride) w.member_u("vertex_stride", t->vertex_stride);
        if (t->padding_byte != 0x7f) w.member_u("padding_byte", t->padding_byte);
        w.member("index_type", name_of(index_type_names, static_cast<uint32_t>(t->index_type)));
        if (t->transform) write_matrix(w, "transform", *t->transform);
        w.member("order", name_of(order_names, static_cast<uint32_t>(t->order)));
        if (t->order_seed != 1) w.member_u("order_seed", t->order_seed);
        write_name_list(w, "flags", geometry_flag_names, g.flags);
        write_range(w, g.range, true);
    } else {
        const auto& a = std::get<AabbGeometry>(g.data);
        w.member("type", std::string_view("aabbs"));
        if (const auto* boxes = std::get_if<std::vector<Aabb>>(&a.source)) {
            w.key("boxes");
            w.begin_array(false);
            for (const auto& box : *boxes) {
                w.begin_array(true);
                for (float x : box.min_max) w.number(x);
                w.end_array();
            }
            w.end_array();
        } else {
            write_generator(w, "generator", std::get<GeneratorCall>(a.source));
        }
        w.member("shape", name_of(shape_names, static_cast<uint32_t>(a.shape)));
        if (!a.reports.empty()) {
            w.key("reports");
            w.begin_array(false);
            for (const auto& list : a.reports) {
                w.begin_array(false);
                for (const auto& r : list) {
                    w.begin_object();
                    w.member_f("t", r.t);
                    w.member_u("hit_kind", r.hit_kind);
                    if (r.after_any_hit)
                        w.member("after_any_hit", name_of(any_hit_action_names, static_cast<uint32_t>(*r.after_any_hit)));
                    w.end_object();
                }
                w.end_array();
            }
            w.end_array();
        }
        w.member_u("stride", a.stride);
        write_name_list(w, "flags", geometry_flag_names, g.flags);
        write_range(w, g.range, false);
    }
    w.end_object();
}

void write_blas(Writer& w, const Blas& b) {
    w.begin_object();
    w.member("name", b.name);
    w.key("geometries");
    w.begin_array(true);
    for (const auto& name : b.geometries) w.string(name);
    w.end_array();
    write_name_list(w, "build_flags", build_flag_names, b.build_flags);
    w.member("compact", b.compact);
    w.member("serialize", b.serialize);
    w.member("clone", b.ops.clone);
    w.member("create_generic", b.ops.create_generic);
    w.member("geometry_pointers", b.ops.pointer_layout);
    w.member("update_out_of_place", b.ops.update_out_of_place);
    w.member("shared_buffer", b.ops.shared_buffer);
    if (!b.updates.empty()) {
        w.key("updates");
        w.begin_array(false);
        for (const auto& step : b.updates) {
            w.begin_object();
            w.key("geometries");
            w.begin_array(false);
            for (const auto& update : step.geometries) {
                w.begin_object();
                w.member("geometry", update.geometry);
                if (const auto* positions = std::get_if<std::vector<Vec3>>(&update.change)) {
                    if (!positions->empty()) write_positions(w, "positions", *positions);
                } else {
                    write_generator(w, "deform", std::get<GeneratorCall>(update.change));
                }
                if (update.transform) write_matrix(w, "transform", *update.transform);
                w.end_object();
            }
            w.end_array();
            w.end_object();
        }
        w.end_array();
    }
    w.end_object();
}

void write_instance_fields(Writer& w, const Instance& instance) {
    write_matrix(w, "transform", instance.transform);
    w.member_u("custom_index", instance.custom_index);
    w.member_u("mask", instance.mask);
    w.member_u("sbt_offset", instance.sbt_offset);
    write_name_list(w, "flags", instance_flag_names, instance.flags);
    w.key("blas");
    if (instance.blas)
        w.string(*instance.blas);
    else
        w.null();
}

void write_instance_change(Writer& w, const InstanceChange& change) {
    w.begin_object();
    w.member_u("instance", change.instance);
    if (change.transform) write_matrix(w, "transform", *change.transform);
    if (change.custom_index) w.member_u("custom_index", *change.custom_index);
    if (change.mask) w.member_u("mask", *change.mask);
    if (change.sbt_offset) w.member_u("sbt_offset", *change.sbt_offset);
    if (change.flags) write_name_list(w, "flags", instance_flag_names, *change.flags);
    if (change.blas) w.member("blas", *change.blas);
    w.end_object();
}

void write_tlas(Writer& w, const Tlas& tlas) {
    w.key("tlas");
    w.begin_object();
    w.key("instances");
    w.begin_array(false);
    for (const auto& item : tlas.instances) {
        w.begin_object();
        if (const auto* instance = std::get_if<Instance>(&item)) {
            write_instance_fields(w, *instance);
        } else {
            const auto& generator = std::get<InstanceGenerator>(item);
            write_generator(w, "generator", generator.call);
            write_instance_fields(w, generator.prototype);
        }
        w.end_object();
    }
    w.end_array();
    write_name_list(w, "build_flags", build_flag_names, tlas.build_flags);
    if (!tlas.frames.empty()) {
        w.key("frames");
        w.begin_array(false);
        for (const auto& frame : tlas.frames) {
            w.begin_object();
            if (frame.motion) write_generator(w, "motion", *frame.motion);
            if (!frame.changes.empty()) {
                w.key("instances");
                w.begin_array(false);
                for (const auto& change : frame.changes) write_instance_change(w, change);
                w.end_array();
            }
            w.end_object();
        }
        w.end_array();
    }
    w.member("frames_as_update", tlas.frames_as_update);
    w.member("compact", tlas.compact);
    w.member("serialize", tlas.serialize);
    w.member("clone", tlas.ops.clone);
    w.member("create_generic", tlas.ops.create_generic);
    w.member("instance_pointers", tlas.ops.pointer_layout);
    w.member_u("primitive_offset", tlas.primitive_offset);
    w.member("shared_buffer", tlas.ops.shared_buffer);
    w.member("instances_written_late", tlas.instances_written_late);
    w.end_object();
}

void write_expectation(Writer& w, const Expectation& e) {
    w.key("expect");
    w.begin_object();
    if (e.outcome) w.member("outcome", std::string_view(*e.outcome == ExpectedOutcome::hit ? "hit" : "miss"));
    if (e.t) w.member_f("t", *e.t);
    if (e.t_tolerance) {
        w.key("t_tolerance");
        w.number(*e.t_tolerance);
    }
    const std::pair<const char*, const std::optional<uint32_t>*> ids[] = {
        {"instance", &e.instance}, {"custom_index", &e.custom_index}, {"geometry", &e.geometry},
        {"primitive", &e.primitive}, {"hit_kind", &e.hit_kind}, {"miss_index", &e.miss_index}};
    for (const auto& [name, value] : ids)
        if (*value) w.member_u(name, **value);
    if (e.barycentric_u) w.member_f("barycentric_u", *e.barycentric_u);
    if (e.barycentric_v) w.member_f("barycentric_v", *e.barycentric_v);
    if (e.barycentric_tolerance) {
        w.key("barycentric_tolerance");
        w.number(*e.barycentric_tolerance);
    }
    if (e.any_hit_count) {
        if (e.any_hit_count->at_least) {
            w.key("any_hit_count");
            w.begin_object();
            w.member_u("at_least", e.any_hit_count->count);
            w.end_object();
        } else {
            w.member_u("any_hit_count", e.any_hit_count->count);
        }
    }
    w.end_object();
}

void write_ray_batch(Writer& w, const RayBatch& b) {
    w.begin_object();
    w.member("name", b.name);
    if (const auto* rays = std::get_if<std::vector<Ray>>(&b.rays)) {
        w.key("rays");
        w.begin_array(false);
        for (uint32_t i = 0; i < rays->size(); ++i) {
            const Ray& ray = (*rays)[i];
            w.begin_object();
            w.key("origin");
            write_vec3(w, ray.origin);
            w.key("direction");
            write_vec3(w, ray.direction);
            w.member_f("tmin", ray.tmin);
            w.member_f("tmax", ray.tmax);
            if (auto it = b.expect.rays.find(i); it != b.expect.rays.end()) write_expectation(w, it->second);
            w.end_object();
        }
        w.end_array();
    } else {
        write_generator(w, "generator", std::get<GeneratorCall>(b.rays));
        if (b.tmin) w.member_f("tmin", *b.tmin);
        if (b.tmax) w.member_f("tmax", *b.tmax);
    }
    write_name_list(w, "flags", ray_flag_names, b.flags);
    w.member_u("cull_mask", b.cull_mask);
    w.member_u("sbt_offset", b.sbt_offset);
    w.member_u("sbt_stride", b.sbt_stride);
    w.member_u("miss_index", b.miss_index);
    if (b.raw_arguments) w.member("raw_arguments", true);
    if (!b.per_ray.empty()) write_per_ray(w, b.per_ray);
    write_name_list(w, "pipeline_flags", pipeline_flag_names, b.pipeline_flags);
    if (b.launch != Launch{}) {
        w.key("launch");
        w.begin_object();
        w.member("command", io::name_of(launch_command_names, static_cast<uint32_t>(b.launch.command)));
        if (b.launch.null_acceleration_structure)
            w.member("acceleration_structure", std::string_view("null"));
        if (b.launch.size) {
            w.key("size");
            w.begin_array(true);
            for (uint32_t d : *b.launch.size) w.unsigned_number(d);
            w.end_array();
        }
        w.end_object();
    }
    if (b.expect.every_ray) write_expectation(w, *b.expect.every_ray);
    w.end_object();
}

}  // namespace

std::string case_to_json_text(const Case& c) {
    Writer w;
    w.begin_object();
    w.member("name", c.name);
    if (!c.description.empty()) w.member("description", c.description);
    w.key("tags");
    w.begin_array(true);
    for (const auto& tag : c.tags) w.string(tag);
    w.end_array();
    w.member("tier", to_string(c.tier));
    write_enum_list(w, "requires", feature_names, c.requires_features);
    w.key("geometries");
    w.begin_array(false);
    for (const auto& g : c.geometries) write_geometry(w, g);
    w.end_array();
    w.key("blases");
    w.begin_array(false);
    for (const auto& b : c.blases) write_blas(w, b);
    w.end_array();
    write_tlas(w, c.tlas);
    w.key("ray_batches");
    w.begin_array(false);
    for (const auto& b : c.ray_batches) write_ray_batch(w, b);
    w.end_array();
    w.key("sbt");
    w.begin_object();
    w.key("hit_groups");
    w.begin_array(false);
    for (const auto& group : c.sbt.hit_groups) {
        w.begin_object();
        w.member("closest_hit", group.closest_hit);
        w.member("any_hit", group.any_hit);
        if (group.any_hit)
            w.member("any_hit_action",
                     name_of(any_hit_action_names, static_cast<uint32_t>(group.any_hit_action)));
        w.member("intersection", group.intersection);
        w.end_object();
    }
    w.end_array();
    w.member_u("miss_shaders", c.sbt.miss_shaders);
    w.end_object();
    w.key("check");
    w.begin_object();
    write_enum_list(w, "probes", probe_names, c.check.probes);
    write_enum_list(w, "apis", api_names, c.check.apis);
    write_enum_list(w, "timed", metric_names, c.check.timed);
    if (!c.check.query_readback.empty())
        write_enum_list(w, "query_readback", structure_query_names, c.check.query_readback);
    if (c.check.reference_sample) w.member_u("reference_sample", *c.check.reference_sample);
    if (c.check.any_hit_log_capacity) w.member_u("any_hit_log_capacity", *c.check.any_hit_log_capacity);
    if (c.check.isolated_timings) {
        w.key("isolated_timings");
        w.boolean(true);
    }
    if (c.check.regression_threshold) {
        w.key("regression_threshold");
        w.number(*c.check.regression_threshold);
    }
    w.key("tolerances");
    w.begin_object();
    if (c.check.tolerances.k_pos) {
        w.key("k_pos");
        w.number(*c.check.tolerances.k_pos);
    }
    if (c.check.tolerances.t_abs) {
        w.key("t_abs");
        w.number(*c.check.tolerances.t_abs);
    }
    if (c.check.tolerances.bary_abs) {
        w.key("bary_abs");
        w.number(*c.check.tolerances.bary_abs);
    }
    w.member("strict", c.check.tolerances.strict);
    w.end_object();
    w.end_object();
    if (c.stress) {
        w.key("stress");
        w.begin_object();
        w.member("series", c.stress->series);
        w.key("x");
        w.number(c.stress->x);
        if (!c.stress->precision_ulps.empty()) {
            w.key("precision_ulps");
            w.begin_object();
            for (const PrecisionField field : precision_fields)
                if (const auto& threshold = c.stress->precision_ulps.of(field)) {
                    w.key(std::string(to_string(field)));
                    w.number(*threshold);
                }
            w.end_object();
        }
        w.end_object();
    }
    w.end_object();
    std::string text = w.take();
    text += '\n';
    return text;
}

}  // namespace asb::model
