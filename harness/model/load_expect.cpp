// Stated expectations ("expect" of a ray batch or of one ray, model/expectation.hpp): reading
// them, and rejecting what cannot hold (a miss with a hit's fields, a t outside the ray's
// interval, an exact any-hit count without NO_DUPLICATE_ANY_HIT_INVOCATION, a hit kind no shader
// can report, a hit kind with the ray-query API).
#include <algorithm>

#include "io/text_format.hpp"
#include "model/load_context.hpp"

namespace asb::model::load {

namespace {

using io::format_number;

constexpr io::NamedValue outcome_names[] = {{"hit", 0}, {"miss", 1}};
constexpr io::NamedValue hit_kind_names[] = {{"front_facing", 0xFE}, {"back_facing", 0xFF}};

std::optional<uint32_t> read_hit_kind(const Value& v) {
    if (v.json().is_string()) return v.enumerator("hit kind", hit_kind_names);
    return v.u32("hit kind", 0, 0xFF, "the probes report 8-bit hit kinds");
}

std::optional<AnyHitCount> read_any_hit_count(const Value& v) {
    AnyHitCount count;
    if (v.json().is_object()) {
        static constexpr std::string_view keys[] = {"at_least"};
        if (!v.object("an any-hit count bound", keys)) return std::nullopt;
        if (!v.has("at_least")) {
            v.fail("expected {\"at_least\": N}");
            return std::nullopt;
        }
        auto n = v["at_least"].u32("at_least");
        if (!n) return std::nullopt;
        count.count = *n;
        count.at_least = true;
        return count;
    }
    auto n = v.u32("any_hit_count (a count, or {\"at_least\": N})");
    if (!n) return std::nullopt;
    count.count = *n;
    return count;
}

template <class T>
void read_optional(const Value& v, const char* key, std::optional<T>& out, bool& ok, auto&& reader) {
    if (!v.has(key)) return;
    auto x = reader(v[key]);
    if (x)
        out = *x;
    else
        ok = false;
}

// A statement whose fields contradict each other.
void check_consistent(const Value& v, const Expectation& e) {
    if (e.outcome == ExpectedOutcome::miss) {
        for (const char* key : {"t", "t_tolerance", "instance", "custom_index", "geometry", "primitive", "hit_kind",
                                "barycentric_u", "barycentric_v", "barycentric_tolerance"})
            if (v.has(key))
                v[key].fail_at_key(std::string("a miss has no ") + key + "; remove it or expect \"hit\"");
    }
    if (e.outcome == ExpectedOutcome::hit && v.has("miss_index"))
        v["miss_index"].fail_at_key("a hit runs no miss shader; remove miss_index or expect \"miss\"");
    if (e.t_tolerance && !e.t) v["t_tolerance"].fail_at_key("t_tolerance needs a stated t");
    if (e.barycentric_tolerance && !e.barycentric_u && !e.barycentric_v)
        v["barycentric_tolerance"].fail_at_key("barycentric_tolerance needs a stated barycentric_u or barycentric_v");
}

}  // namespace

std::optional<Expectation> read_expectation(const Value& v) {
    if (!check_object(v, "expectation", "an expectation (an object)")) return std::nullopt;
    Expectation e;
    bool ok = true;
    auto u32_of = [](const char* what) { return [what](const Value& x) { return x.u32(what, 0, 0xFFFFFF, "24 bits"); }; };
    if (v.has("outcome")) {
        if (auto o = v["outcome"].enumerator("outcome", outcome_names))
            e.outcome = *o == 0 ? ExpectedOutcome::hit : ExpectedOutcome::miss;
        else
            ok = false;
    }
    read_optional(v, "t", e.t, ok, [](const Value& x) { return x.float32("t", NonFinite::rejected); });
    read_optional(v, "t_tolerance", e.t_tolerance, ok, [](const Value& x) -> std::optional<double> {
        auto tol = x.number("t_tolerance", NonFinite::rejected);
        if (tol && !(*tol >= 0)) {
            x.fail("t_tolerance must not be negative");
            return std::nullopt;
        }
        return tol;
    });
    read_optional(v, "instance", e.instance, ok, u32_of("instance"));
    read_optional(v, "custom_index", e.custom_index, ok, u32_of("custom_index"));
    read_optional(v, "geometry", e.geometry, ok, u32_of("geometry"));
    read_optional(v, "primitive", e.primitive, ok,
                  [](const Value& x) { return x.u32("primitive"); });
    read_optional(v, "hit_kind", e.hit_kind, ok, read_hit_kind);
    read_optional(v, "any_hit_count", e.any_hit_count, ok, read_any_hit_count);
    read_optional(v, "miss_index", e.miss_index, ok,
                  [](const Value& x) { return x.u32("miss_index", 0, 0xFFFF, "16 bits"); });
    read_optional(v, "barycentric_u", e.barycentric_u, ok,
                  [](const Value& x) { return x.float32("barycentric_u", NonFinite::rejected); });
    read_optional(v, "barycentric_v", e.barycentric_v, ok,
                  [](const Value& x) { return x.float32("barycentric_v", NonFinite::rejected); });
    read_optional(v, "barycentric_tolerance", e.barycentric_tolerance, ok, [](const Value& x) -> std::optional<double> {
        auto tol = x.number("barycentric_tolerance", NonFinite::rejected);
        if (tol && !(*tol >= 0)) {
            x.fail("barycentric_tolerance must not be negative");
            return std::nullopt;
        }
        return tol;
    });
    if (!ok) return std::nullopt;
    check_consistent(v, e);
    return e;
}

// A stated t outside [tmin, tmax] of an explicit ray is never a hit (R5.5).
void check_ray_expectation(const Value& v, const Ray& ray, const Expectation& e) {
    if (e.t && !(*e.t >= ray.tmin && *e.t <= ray.tmax))
        v.fail_at("/t", "the stated t " + format_number(*e.t) + " is outside the ray's [tmin, tmax] = [" +
                            format_number(ray.tmin) + ", " + format_number(ray.tmax) + "]: it cannot hold");
}

// What needs the whole case: the APIs (hit kind), the geometry flags (exact any-hit counts), the
// ray count and the table's sizes.
void check_expectations(CaseBuilder& b) {
    const Case& c = b.result;
    const bool query = std::find(c.check.apis.begin(), c.check.apis.end(), Api::ray_query) != c.check.apis.end();
    const bool all_no_duplicate = std::all_of(c.geometries.begin(), c.geometries.end(), [](const Geometry& g) {
        return (g.flags & (geometry_flag::no_duplicate_any_hit | geometry_flag::opaque)) != 0;
    });
    for (const auto& site : b.expectation_sites) {
        if (site.batch >= c.ray_batches.size()) continue;
        const RayBatch& batch = c.ray_batches[site.batch];
        const Expectation& e = site.ray ? batch.expect.rays.at(*site.ray) : *batch.expect.every_ray;
        if (e.hit_kind && query)  // (a ray query's candidate has a type, triangle or AABB)
            site.origin.fail("/hit_kind",
                             "ray query has no hit kind (the committed intersection has a type, not a kind): "
                             "state hit_kind only in a case whose check.apis is [\"pipeline\"]");
        if (e.any_hit_count && !e.any_hit_count->at_least && e.any_hit_count->count > 0 && !all_no_duplicate)
            site.origin.fail("/any_hit_count",
                             "an exact any-hit count holds only when every geometry is opaque or flagged "
                             "no_duplicate_any_hit (an implementation may invoke any-hit more than once per "
                             "primitive otherwise); state {\"at_least\": " +
                                 std::to_string(e.any_hit_count->count) + "} or add the flag");
        const bool hit_fields = e.t || e.instance || e.custom_index || e.geometry || e.primitive || e.hit_kind ||
                                e.barycentric_u || e.barycentric_v;
        if (hit_fields && (batch.flags & ray_flag::skip_closest_hit_shader) &&
            std::find(c.check.apis.begin(), c.check.apis.end(), Api::pipeline) != c.check.apis.end())
            site.origin.fail("", "with the ray flag skip_closest_hit_shader no closest-hit records a hit's t, "
                                 "instance, geometry, primitive or hit kind: state only outcome, any_hit_count");
        if (c.check.reference_sample)
            site.origin.fail("", "a case with check.reference_sample checks only a sample of its rays against "
                                 "the reference: stated expectations need every ray checked (remove one)");
        if (e.miss_index && *e.miss_index >= c.sbt.miss_shaders)
            site.origin.fail("/miss_index", "miss_index " + std::to_string(*e.miss_index) + " is past the " +
                                                std::to_string(c.sbt.miss_shaders) + " miss shader(s) of the sbt");
    }
}

}  // namespace asb::model::load
