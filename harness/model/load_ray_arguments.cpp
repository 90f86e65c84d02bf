// The traceRayEXT arguments of a ray batch: flags, cull_mask, sbt_offset, sbt_stride and
// miss_index for the whole batch, "per_ray" lists that vary them ray by ray, and "raw_arguments",
// which lets values carry bits above their widths (the device must ignore those bits; the
// reference masks them, docs/oracle.md R5.6 and R6.2).
#include <limits>

#include "model/load_context.hpp"
#include "model/load_tables.hpp"
#include "model/spec_widths.hpp"

namespace asb::model::load {

namespace {

// The four numeric arguments: their keys, widths and where the batch and "per_ray" keep them.
struct NumericArgument {
    const char* key;
    uint32_t mask;
    const char* width;
    uint32_t RayBatch::*batch_value;
    std::vector<uint32_t> PerRayArguments::*per_ray_values;
};
constexpr NumericArgument numeric_arguments[] = {
    {"cull_mask", cull_mask_mask, "8 bits", &RayBatch::cull_mask, &PerRayArguments::cull_mask},
    {"sbt_offset", sbt_record_offset_mask, "GLSL uses only its 4 low bits", &RayBatch::sbt_offset,
     &PerRayArguments::sbt_offset},
    {"sbt_stride", sbt_record_stride_mask, "GLSL uses only its 4 low bits", &RayBatch::sbt_stride,
     &PerRayArguments::sbt_stride},
    {"miss_index", miss_index_mask, "GLSL uses only its 16 low bits", &RayBatch::miss_index,
     &PerRayArguments::miss_index},
};

// Longest per-ray list: a cycle or choice set, not a second copy of the rays.
constexpr uint32_t per_ray_list_limit = 4096;

std::optional<uint32_t> read_argument(const Value& v, const NumericArgument& a, bool raw) {
    if (raw) return v.u32(a.key, 0, std::numeric_limits<uint32_t>::max(), "32 bits");
    const std::string limit = std::string(a.width) + "; \"raw_arguments\": true passes higher bits, which are ignored";
    return v.u32(a.key, 0, a.mask, limit);
}

// The VUIDs of OpTraceRayKHR on the combinations of ray flags (reported at `at`) and with the
// pipeline flags (at `pipeline_at`).
void check_ray_flags(const Origin& o, const std::string& at, const std::string& pipeline_at, uint32_t flags,
                     uint32_t pipeline_flags) {
    const auto count = [&](std::initializer_list<uint32_t> bits) {
        int n = 0;
        for (auto bit : bits) n += (flags & bit) ? 1 : 0;
        return n;
    };
    using namespace ray_flag;
    if (count({opaque, no_opaque, cull_opaque, cull_no_opaque}) > 1)
        o.fail(at, "at most one of the ray flags opaque, no_opaque, cull_opaque and cull_no_opaque may be set "
                   "(VUID-RuntimeSpirv-OpTraceRayKHR-06893)");
    if ((flags & skip_triangles) && (flags & skip_aabbs))
        o.fail(at, "the ray flags skip_triangles and skip_aabbs must not be used together "
                   "(VUID-RuntimeSpirv-OpTraceRayKHR-06552)");
    if (count({skip_triangles, cull_back_facing_triangles, cull_front_facing_triangles}) > 1)
        o.fail(at, "at most one of the ray flags skip_triangles, cull_back_facing_triangles and "
                   "cull_front_facing_triangles may be set (VUID-RuntimeSpirv-OpTraceRayKHR-06892)");
    if ((flags & skip_triangles) && (pipeline_flags & pipeline_flag::skip_aabbs))
        o.fail(pipeline_at, "the ray flag skip_triangles must not be used with the pipeline flag skip_aabbs "
                   "(VUID-RuntimeSpirv-OpTraceRayKHR-06553)");
    if ((flags & skip_aabbs) && (pipeline_flags & pipeline_flag::skip_triangles))
        o.fail(pipeline_at, "the ray flag skip_aabbs must not be used with the pipeline flag skip_triangles "
                   "(VUID-RuntimeSpirv-OpTraceRayKHR-06554)");
}

// A non-empty list of at most per_ray_list_limit elements, each read by `element`.
template <typename Read>
bool read_list(const Value& v, const char* key, std::vector<uint32_t>& out, Read&& element) {
    const std::string what = std::string("per_ray ") + key + " (a non-empty array)";
    bool elements_ok = true;
    bool ok = v.for_each_element(what, [&](const Value& e) {
        if (auto x = element(e))
            out.push_back(*x);
        else
            elements_ok = false;
    });
    ok = ok && elements_ok;
    if (ok && (out.empty() || out.size() > per_ray_list_limit)) {
        v.fail(std::string("per_ray ") + key + " must have 1 to " + std::to_string(per_ray_list_limit) +
               " elements, found " + std::to_string(v.size()));
        ok = false;
    }
    return ok;
}

void read_per_ray(const Value& v, Origin& origin, RayBatch& batch) {
    if (!check_object(v, "per_ray", "per-ray arguments")) {
        origin.valid = false;
        return;
    }
    PerRayArguments& p = batch.per_ray;
    bool ok = true;
    if (v.has("flags"))
        ok &= read_list(v["flags"], "flags", p.flags,
                        [](const Value& e) { return e.flag_bits("ray flag", ray_flag_names); });
    for (const auto& a : numeric_arguments)
        if (v.has(a.key))
            ok &= read_list(v[a.key], a.key, p.*a.per_ray_values,
                            [&](const Value& e) { return read_argument(e, a, batch.raw_arguments); });
    if (v.has("seed")) {
        if (auto seed = v["seed"].unsigned_integer("seed", 0, std::numeric_limits<uint64_t>::max()))
            p.seed = *seed;
        else
            ok = false;
    }
    if (ok && p.empty()) {
        v.fail("per_ray needs at least one of flags, cull_mask, sbt_offset, sbt_stride and miss_index");
        ok = false;
    }
    for (std::size_t k = 0; k < p.flags.size(); ++k)
        check_ray_flags(origin, "/per_ray/flags/" + std::to_string(k), "/per_ray/flags/" + std::to_string(k),
                        p.flags[k], batch.pipeline_flags);
    if (!ok) origin.valid = false;
}

// One field's choices: the per-ray list's elements, else the batch's value; masked.
std::vector<TraceChoice> choices(const RayBatch& batch, const NumericArgument& a) {
    std::vector<TraceChoice> out;
    const auto& list = batch.per_ray.*a.per_ray_values;
    for (std::size_t k = 0; k < list.size(); ++k)
        out.push_back({list[k] & a.mask, std::string("/per_ray/") + a.key + "/" + std::to_string(k)});
    if (out.empty()) out.push_back({batch.*a.batch_value & a.mask, std::string("/") + a.key});
    return out;
}

}  // namespace

void read_trace_arguments(const Value& v, Origin& origin, RayBatch& batch) {
    if (v.has("raw_arguments"))
        if (auto raw = v["raw_arguments"].boolean("raw_arguments")) batch.raw_arguments = *raw;
    if (v.has("flags"))
        if (auto bits = v["flags"].flag_bits("ray flag", ray_flag_names)) batch.flags = *bits;
    check_ray_flags(origin, "/flags", "/pipeline_flags", batch.flags, batch.pipeline_flags);
    for (const auto& a : numeric_arguments)
        if (v.has(a.key))
            if (auto x = read_argument(v[a.key], a, batch.raw_arguments)) batch.*a.batch_value = *x;
    if (v.has("per_ray")) read_per_ray(v["per_ray"], origin, batch);
}

std::vector<TraceChoice> miss_index_choices(const RayBatch& batch) {
    return choices(batch, numeric_arguments[3]);
}

std::vector<std::pair<TraceChoice, TraceChoice>> sbt_choices(const RayBatch& batch) {
    // Every pair of the listed offsets and strides: a seeded choice may pair any two.
    std::vector<std::pair<TraceChoice, TraceChoice>> out;
    for (const auto& offset : choices(batch, numeric_arguments[1]))
        for (const auto& stride : choices(batch, numeric_arguments[2])) out.push_back({offset, stride});
    return out;
}

}  // namespace asb::model::load
