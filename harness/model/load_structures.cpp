// Acceleration structures: BLASes (with their update steps), instances and the TLAS.
#include "model/load_context.hpp"
#include "model/load_tables.hpp"
#include "model/spec_widths.hpp"

namespace asb::model::load {

namespace {

void check_build_flags(const Origin& origin, std::string_view sub, uint32_t bits) {
    if ((bits & build_flag::prefer_fast_trace) && (bits & build_flag::prefer_fast_build))
        origin.fail(sub,
                    "build flags \"prefer_fast_trace\" and \"prefer_fast_build\" must not be used together");
}

// ---- BLAS ----

std::optional<GeometryUpdate> read_geometry_update(const Source& s, const Value& v) {
    if (!check_object(v, "geometry_update", "a geometry update")) return std::nullopt;
    GeometryUpdate update;
    bool ok = true;
    if (!v.has("geometry")) {
        v.fail("a geometry update needs \"geometry\" (the name of a geometry of the BLAS)");
        ok = false;
    } else if (auto name = read_name(v["geometry"], "the geometry name")) {
        update.geometry = *name;
    } else {
        ok = false;
    }
    const bool has_positions = v.has("positions"), has_deform = v.has("deform"), has_transform = v.has("transform");
    if (has_positions && has_deform) {
        v.fail("a geometry update takes one of \"positions\" and \"deform\", not both");
        return std::nullopt;
    }
    if (!has_positions && !has_deform && !has_transform) {
        v.fail("a geometry update needs \"positions\", \"deform\" or \"transform\" (new geometry transform values)");
        return std::nullopt;
    }
    if (has_transform) {
        if (auto m = read_transform(v["transform"], false))
            update.transform = *m;
        else
            ok = false;
    }
    if (!has_positions && !has_deform) {
        update.change = std::vector<Vec3>{};  // the positions stay as they were
    } else if (has_positions) {
        std::vector<Vec3> positions;
        if (!read_positions(s, v["positions"], positions)) ok = false;
        update.change = std::move(positions);
    } else if (auto call = read_generator(v["deform"], GeneratorUse::deformation)) {
        update.change = std::move(*call);
    } else {
        ok = false;
    }
    if (!ok) return std::nullopt;
    return update;
}

// One update step into b.updates; false when a part of it is wrong.
bool read_update_step(const Source& s, const Value& step_v, Blas& b) {
    if (!check_object(step_v, "update_step", "an update step")) return false;
    bool ok = true;
    UpdateStep step;
    if (!step_v.has("geometries")) {
        step_v.fail("an update step needs \"geometries\"");
        ok = false;
    } else {
        step_v["geometries"].for_each_element("geometries (an array of geometry updates)",
                                              [&](const Value& u) {
                                                  if (auto update = read_geometry_update(s, u))
                                                      step.geometries.push_back(std::move(*update));
                                                  else
                                                      ok = false;
                                              });
    }
    b.updates.push_back(std::move(step));
    return ok;
}

// "geometries": the names of the BLAS's geometries, in build order.
bool read_blas_geometries(const Value& v, Blas& b) {
    if (!v.has("geometries")) {
        v.fail("a BLAS needs \"geometries\" (names of geometries, in build order)");
        return false;
    }
    const Value gv = v["geometries"];
    if (!gv.array("geometries (an array of geometry names)")) return false;
    bool ok = true;
    for (std::size_t i = 0; i < gv.size(); ++i) {
        if (auto name = read_name(gv[i], "a geometry name"))
            b.geometries.push_back(*name);
        else
            ok = false;
    }
    return ok;
}

// "clone", "create_generic" and the pointer layout (`pointers_key`) of a BLAS or the TLAS.
void read_structure_ops(const Value& v, const char* pointers_key, StructureOps& ops) {
    if (v.has("clone")) {
        if (auto c = v["clone"].boolean("clone")) ops.clone = *c;
    }
    if (v.has("create_generic")) {
        if (auto c = v["create_generic"].boolean("create_generic")) ops.create_generic = *c;
    }
    if (v.has(pointers_key)) {
        if (auto c = v[pointers_key].boolean(pointers_key)) ops.pointer_layout = *c;
    }
    if (v.has("shared_buffer")) {
        if (auto c = v["shared_buffer"].boolean("shared_buffer")) ops.shared_buffer = *c;
    }
}

// ---- instances ----

bool read_instance_fields(const Value& v, Instance& instance, bool& blas_given) {
    bool ok = true;
    if (v.has("transform")) {
        if (auto m = read_transform(v["transform"], true))
            instance.transform = *m;
        else
            ok = false;
    }
    if (v.has("custom_index")) {
        if (auto x = v["custom_index"].u32("custom_index", 0, instance_custom_index_mask, "24 bits"))
            instance.custom_index = *x;
        else
            ok = false;
    }
    if (v.has("mask")) {
        if (auto x = v["mask"].u32("mask", 0, instance_mask_mask, "8 bits"))
            instance.mask = *x;
        else
            ok = false;
    }
    if (v.has("sbt_offset")) {
        if (auto x = v["sbt_offset"].u32("sbt_offset", 0, instance_sbt_offset_mask, "24 bits"))
            instance.sbt_offset = *x;
        else
            ok = false;
    }
    if (v.has("flags")) {
        if (auto bits = v["flags"].flag_bits("instance flag", instance_flag_names))
            instance.flags = *bits;
        else
            ok = false;
    }
    blas_given = v.has("blas");
    if (blas_given) {
        if (v.json()["blas"].is_null())
            instance.blas = std::nullopt;
        else if (auto name = read_name(v["blas"], "the BLAS name (or null)"))
            instance.blas = *name;
        else
            ok = false;
    }
    if ((instance.flags & instance_flag::force_opaque) && (instance.flags & instance_flag::force_no_opaque)) {
        v.fail_at("/flags",
                  "instance flags \"force_opaque\" and \"force_no_opaque\" must not be used together");
        ok = false;
    }
    if (auto problem = transform_problem(instance.transform); !problem.empty() && v.has("transform")) {
        v.fail_at("/transform", "the instance transform " + problem);
        ok = false;
    }
    return ok;
}

// One instance change of a frame: the index and the fields it replaces.
std::optional<InstanceChange> read_instance_change(const Value& v) {
    if (!check_object(v, "instance_change", "an instance change")) return std::nullopt;
    InstanceChange change;
    if (!v.has("instance")) {
        v.fail("an instance change needs \"instance\" (the index of an instance of the TLAS)");
        return std::nullopt;
    }
    auto index = v["instance"].u32("instance", 0, 0xFFFFFFFFu, "an instance index");
    if (!index) return std::nullopt;
    change.instance = *index;
    Instance fields;
    bool blas_given = false;
    if (!read_instance_fields(v, fields, blas_given)) return std::nullopt;
    if (v.has("transform")) change.transform = fields.transform;
    if (v.has("custom_index")) change.custom_index = fields.custom_index;
    if (v.has("mask")) change.mask = fields.mask;
    if (v.has("sbt_offset")) change.sbt_offset = fields.sbt_offset;
    if (v.has("flags")) change.flags = fields.flags;
    if (blas_given) {
        if (!fields.blas) {
            v.fail_at("/blas",
                      "a frame cannot make an instance inactive: an update must keep each instance active or "
                      "inactive (Inactive Primitives and Instances); give another BLAS");
            return std::nullopt;
        }
        change.blas = fields.blas;
    }
    return change;
}

std::optional<TlasFrame> read_frame(const Value& f) {
    if (!check_object(f, "frame", "a TLAS frame")) return std::nullopt;
    if (!f.has("motion") && !f.has("instances")) {
        f.fail("a TLAS frame needs \"motion\" (a motion generator), \"instances\" (instance changes) or both");
        return std::nullopt;
    }
    TlasFrame frame;
    bool ok = true;
    if (f.has("motion")) {
        if (auto call = read_generator(f["motion"], GeneratorUse::motion))
            frame.motion = std::move(*call);
        else
            ok = false;
    }
    if (f.has("instances")) {
        f["instances"].for_each_element("instances (an array of instance changes)", [&](const Value& c) {
            if (auto change = read_instance_change(c))
                frame.changes.push_back(std::move(*change));
            else
                ok = false;
        });
    }
    if (!ok) return std::nullopt;
    return frame;
}

}  // namespace

void read_blas(CaseBuilder& b, const Source& s, const Value& v) {
    if (!check_object(v, "blas", "a BLAS")) return;
    Origin origin{&s, v.pointer(), true};
    Blas blas;
    if (!v.has("name")) {
        v.fail("a BLAS needs \"name\"");
        return;
    }
    if (auto name = read_name(v["name"], "the BLAS name"))
        blas.name = *name;
    else
        return;
    if (!read_blas_geometries(v, blas)) origin.valid = false;
    if (v.has("build_flags")) {
        if (auto bits = v["build_flags"].flag_bits("build flag", build_flag_names))
            blas.build_flags = *bits;
        else
            origin.valid = false;
    }
    if (v.has("compact")) {
        if (auto c = v["compact"].boolean("compact")) blas.compact = *c;
    }
    if (v.has("serialize")) {
        if (auto c = v["serialize"].boolean("serialize")) blas.serialize = *c;
    }
    read_structure_ops(v, "geometry_pointers", blas.ops);
    if (v.has("update_out_of_place")) {
        if (auto c = v["update_out_of_place"].boolean("update_out_of_place")) blas.ops.update_out_of_place = *c;
    }
    if (v.has("updates")) {
        v["updates"].for_each_element("updates (an array of update steps)", [&](const Value& step_v) {
            if (!read_update_step(s, step_v, blas)) origin.valid = false;
        });
    }
    check_build_flags(origin, "/build_flags", blas.build_flags);
    if (blas.compact && !(blas.build_flags & build_flag::allow_compaction))
        origin.fail("/compact", "compact needs the build flag \"allow_compaction\"");
    if (blas.ops.update_out_of_place && blas.updates.empty())
        origin.fail("/update_out_of_place", "update_out_of_place needs \"updates\"");
    if (!blas.updates.empty() && !(blas.build_flags & build_flag::allow_update))
        origin.fail("/updates",
                    "updates need the build flag \"allow_update\" "
                    "(VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03667)");
    b.result.blases.push_back(std::move(blas));
    b.blas_origins.push_back(origin);
}

void read_instance(CaseBuilder& b, const Source& s, const Value& v) {
    if (!v.object("an instance")) return;
    Origin origin{&s, v.pointer(), true};
    bool blas_given = false;
    if (v.has("generator")) {
        check_object(v, "instance_generator", "an instance generator");
        InstanceGenerator generator;
        if (auto call = read_generator(v["generator"], GeneratorUse::instances))
            generator.call = std::move(*call);
        else
            origin.valid = false;
        if (!read_instance_fields(v, generator.prototype, blas_given)) origin.valid = false;
        b.result.tlas.instances.emplace_back(std::move(generator));
    } else {
        check_object(v, "instance", "an instance");
        Instance instance;
        if (!read_instance_fields(v, instance, blas_given)) origin.valid = false;
        b.result.tlas.instances.emplace_back(std::move(instance));
    }
    b.instance_origins.push_back(origin);
    b.instance_blas_given.push_back(blas_given);
}

void read_tlas_rest(CaseBuilder& b, const Source& s, const Value& v) {
    Tlas& tlas = b.result.tlas;
    if (v.has("build_flags")) {
        if (auto bits = v["build_flags"].flag_bits("build flag", build_flag_names)) tlas.build_flags = *bits;
    }
    check_build_flags(Origin{&s, v.pointer(), true}, "/build_flags", tlas.build_flags);
    if (v.has("frames")) {
        v["frames"].for_each_element("frames (an array of {\"motion\": generator, \"instances\": changes})",
                                     [&](const Value& f) {
                                         if (auto frame = read_frame(f)) tlas.frames.push_back(std::move(*frame));
                                     });
    }
    if (v.has("frames_as_update")) {
        if (auto update = v["frames_as_update"].boolean("frames_as_update")) tlas.frames_as_update = *update;
    }
    if (v.has("compact")) {
        if (auto c = v["compact"].boolean("compact")) tlas.compact = *c;
    }
    if (v.has("serialize")) {
        if (auto c = v["serialize"].boolean("serialize")) tlas.serialize = *c;
    }
    read_structure_ops(v, "instance_pointers", tlas.ops);
    if (v.has("primitive_offset")) {
        // VUID-VkAccelerationStructureBuildRangeInfoKHR-primitiveOffset-03660: a multiple of 16.
        if (auto x = v["primitive_offset"].u32("primitive_offset", 0, 1u << 20, "bytes, at most 1 MiB"); x && *x % 16 != 0)
            v.fail_at("/primitive_offset", "the instances' primitive_offset must be a multiple of 16 bytes");
        else if (x)
            tlas.primitive_offset = *x;
    }
    if (v.has("instances_written_late")) {
        if (auto c = v["instances_written_late"].boolean("instances_written_late")) tlas.instances_written_late = *c;
    }
    if (tlas.compact && !(tlas.build_flags & build_flag::allow_compaction))
        v.fail_at("/compact", "compact needs the TLAS build flag \"allow_compaction\"");
    if (tlas.frames_as_update && !(tlas.build_flags & build_flag::allow_update))
        v.fail_at("/frames_as_update", "frames_as_update needs the TLAS build flag \"allow_update\"");
}

}  // namespace asb::model::load
