// Ray batches: explicit rays or a ray generator, and the ray and pipeline flags they trace with.
#include <cmath>

#include "io/text_format.hpp"
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

namespace {

using io::format_number;

// Finite origin and direction, a non-zero direction, 0 <= tmin <= tmax.
bool check_ray(const Value& v, const Ray& ray) {
    bool ok = true;
    for (const char* part : {"origin", "direction"}) {
        const Vec3& vec = part[0] == 'o' ? ray.origin : ray.direction;
        for (std::size_t i = 0; i < 3; ++i)
            if (!std::isfinite(vec[i])) {
                v[part][i].fail(
                    std::string("ray ") + part + " component " + std::to_string(i) + " is " +
                    format_number(vec[i]) +
                    "; origin and direction must be finite (VUID-RuntimeSpirv-OpTraceRayKHR-06355)");
                ok = false;
            }
    }
    if (ok && ray.direction[0] == 0 && ray.direction[1] == 0 && ray.direction[2] == 0) {
        v.fail_at("/direction", "the ray direction is zero; traversal is undefined for it");
        ok = false;
    }
    const std::string tmin_sub = v.has("tmin") ? "/tmin" : "";
    const std::string tmax_sub = v.has("tmax") ? "/tmax" : "";
    if (!(ray.tmin >= 0)) {
        v.fail_at(tmin_sub, "tmin must be non-negative and not NaN, found " + format_number(ray.tmin) +
                                " (VUID-RuntimeSpirv-OpTraceRayKHR-06356)");
        ok = false;
    } else if (std::isnan(ray.tmax) || ray.tmax < ray.tmin) {
        v.fail_at(tmax_sub, "tmax " + format_number(ray.tmax) + " must not be less than tmin " +
                                format_number(ray.tmin) + " nor NaN (VUID-RuntimeSpirv-OpTraceRayKHR-06357)");
        ok = false;
    }
    return ok;
}

std::optional<Ray> read_ray(const Value& v, std::optional<float> default_tmin,
                            std::optional<float> default_tmax) {
    if (!check_object(v, "ray", "a ray")) return std::nullopt;
    Ray ray;
    if (default_tmin) ray.tmin = *default_tmin;
    if (default_tmax) ray.tmax = *default_tmax;
    bool ok = true;
    if (v.has("origin")) {
        if (auto p = v["origin"].floats<3>("origin [x, y, z]", NonFinite::spelled))
            ray.origin = *p;
        else
            ok = false;
    }
    if (v.has("direction")) {
        if (auto d = v["direction"].floats<3>("direction [x, y, z]", NonFinite::spelled))
            ray.direction = *d;
        else
            ok = false;
    }
    if (v.has("tmin")) {
        if (auto x = v["tmin"].float32("tmin", NonFinite::spelled))
            ray.tmin = *x;
        else
            ok = false;
    }
    if (v.has("tmax")) {
        if (auto x = v["tmax"].float32("tmax", NonFinite::spelled))
            ray.tmax = *x;
        else
            ok = false;
    }
    if (!ok || !check_ray(v, ray)) return std::nullopt;
    return ray;
}

// One ray's "expect": its fields override the batch's.
void read_ray_expect(const Value& r, Origin& origin, const Ray& ray, uint32_t index, RayBatch& batch) {
    auto e = read_expectation(r["expect"]);
    if (!e) {
        origin.valid = false;
        return;
    }
    check_ray_expectation(r["expect"], ray, *e);
    batch.expect.rays[index] = *e;
}

// The batch's rays: explicit, or a generator with the batch's tmin and tmax.
void read_batch_rays(const Source& s, const Value& v, Origin& origin, RayBatch& batch) {
    std::optional<float> batch_tmin, batch_tmax;
    if (v.has("tmin")) batch_tmin = v["tmin"].float32("tmin", NonFinite::spelled);
    if (v.has("tmax")) batch_tmax = v["tmax"].float32("tmax", NonFinite::spelled);
    const bool has_rays = v.has("rays"), has_generator = v.has("generator");
    if (has_rays == has_generator) {
        v.fail("a ray batch takes exactly one of \"rays\" and \"generator\"");
        origin.valid = false;
        return;
    }
    if (has_rays && is_binary_reference(v["rays"])) {
        std::vector<Ray> rays;
        if (!read_binary_rays(s, v["rays"], batch_tmin, batch_tmax, rays)) origin.valid = false;
        batch.rays = std::move(rays);
        return;
    }
    if (has_rays) {
        std::vector<Ray> rays;
        uint32_t index = 0;
        v["rays"].for_each_element("rays (an array of ray objects)", [&](const Value& r) {
            if (auto ray = read_ray(r, batch_tmin, batch_tmax)) {
                rays.push_back(*ray);
                if (r.has("expect")) read_ray_expect(r, origin, *ray, index, batch);
            } else {
                origin.valid = false;
            }
            ++index;
        });
        batch.rays = std::move(rays);
        return;
    }
    auto call = read_generator(v["generator"], GeneratorUse::rays);
    if (!call) {
        origin.valid = false;
        return;
    }
    batch.rays = std::move(*call);
    batch.tmin = batch_tmin;
    batch.tmax = batch_tmax;
    const float tmin = batch_tmin.value_or(0.0f);
    if (batch_tmin && !(*batch_tmin >= 0))
        v.fail_at("/tmin", "tmin must be non-negative and not NaN, found " + format_number(*batch_tmin));
    if (batch_tmax && (std::isnan(*batch_tmax) || *batch_tmax < tmin))
        v.fail_at("/tmax", "tmax must not be less than tmin " + format_number(tmin) + " nor NaN, found " +
                               format_number(*batch_tmax));
}

}  // namespace

void read_ray_batch(CaseBuilder& b, const Source& s, const Value& v) {
    if (!check_object(v, "ray_batch", "a ray batch")) return;
    Origin origin{&s, v.pointer(), true};
    RayBatch batch;
    if (v.has("name")) {
        if (auto name = read_name(v["name"], "the ray batch name"))
            batch.name = *name;
        else
            origin.valid = false;
    } else {
        batch.name = "batch" + std::to_string(b.result.ray_batches.size());
    }
    read_batch_rays(s, v, origin, batch);
    if (v.has("pipeline_flags")) {
        if (auto bits = v["pipeline_flags"].flag_bits("pipeline flag", pipeline_flag_names))
            batch.pipeline_flags = *bits;
    }
    read_trace_arguments(v, origin, batch);
    if (v.has("launch")) read_launch(v["launch"], origin, batch);
    if (v.has("expect")) {
        if (auto e = read_expectation(v["expect"]))
            batch.expect.every_ray = *e;
        else
            origin.valid = false;
    }
    const std::size_t index = b.result.ray_batches.size();
    if (batch.expect.every_ray)
        b.expectation_sites.push_back({index, std::nullopt, Origin{&s, v.pointer() + "/expect", true}});
    for (const auto& [ray, e] : batch.expect.rays)
        b.expectation_sites.push_back(
            {index, ray, Origin{&s, v.pointer() + "/rays/" + std::to_string(ray) + "/expect", true}});
    b.result.ray_batches.push_back(std::move(batch));
    b.batch_origins.push_back(origin);
}

}  // namespace asb::model::load
