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

std::optional<GeometryUpdate> read_geometry_update(const Value& v) {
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
    const bool has_positions = v.has("positions"), has_deform = v.has("deform");
    if (has_positions == has_deform) {
        v.fail("a geometry update takes exactly one of \"positions\" and \"deform\"");
        return std::nullopt;
    }
    if (has_positions) {
        std::vector<Vec3> positions;
        if (!read_positions(v["positions"], positions)) ok = false;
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
bool read_update_step(const Value& step_v, Blas& b) {
    if (!check_object(step_v, "update_step", "an update step")) return false;
    bool ok = true;
    UpdateStep step;
    if (!step_v.has("geometries")) {
        step_v.fail("an update step needs \"geometries\"");
        ok = false;
    } else {
        step_v["geometries"].for_each_element("geometries (an array of geometry updates)",
                                              [&](const Value& u) {
                                                  if (auto update = read_geometry_update(u))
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
    if (v.has("updates")) {
        v["updates"].for_each_element("updates (an array of update steps)", [&](const Value& step_v) {
            if (!read_update_step(step_v, blas)) origin.valid = false;
        });
    }
    check_build_flags(origin, "/build_flags", blas.build_flags);
    if (blas.compact && !(blas.build_flags & build_flag::allow_compaction))
        origin.fail("/compact", "compact needs the build flag \"allow_compaction\"");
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
        v["frames"].for_each_element("frames (an array of {\"motion\": generator})", [&](const Value& f) {
            if (!check_object(f, "frame", "a TLAS frame")) return;
            if (!f.has("motion")) {
                f.fail("a TLAS frame needs \"motion\" (a motion generator)");
                return;
            }
            if (auto call = read_generator(f["motion"], GeneratorUse::motion))
                tlas.frames.push_back(TlasFrame{std::move(*call)});
        });
    }
    if (v.has("frames_as_update")) {
        if (auto update = v["frames_as_update"].boolean("frames_as_update")) tlas.frames_as_update = *update;
    }
    if (tlas.frames_as_update && !(tlas.build_flags & build_flag::allow_update))
        v.fail_at("/frames_as_update", "frames_as_update needs the TLAS build flag \"allow_update\"");
}

}  // namespace asb::model::load
