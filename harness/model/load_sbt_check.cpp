// The shader binding table, what to check and time, and the stress point of a case.
#include <algorithm>
#include <cmath>

#include "io/text_format.hpp"
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

namespace {

using io::format_number;

HitGroup read_hit_group(const Value& h) {
    HitGroup group;
    if (!check_object(h, "hit_group", "a hit group")) return group;
    if (h.has("closest_hit"))
        if (auto x = h["closest_hit"].boolean("closest_hit")) group.closest_hit = *x;
    if (h.has("any_hit"))
        if (auto x = h["any_hit"].boolean("any_hit")) group.any_hit = *x;
    if (h.has("intersection"))
        if (auto x = h["intersection"].boolean("intersection")) group.intersection = *x;
    if (h.has("any_hit_action")) {
        if (auto a = h["any_hit_action"].enumerator("any-hit action", any_hit_action_names))
            group.any_hit_action = static_cast<AnyHitAction>(*a);
        if (!group.any_hit) h["any_hit_action"].fail("any_hit_action needs \"any_hit\": true");
    }
    return group;
}

void read_tolerances(const Value& t, Tolerances& tolerances) {
    if (!check_object(t, "tolerances", "the tolerances")) return;
    auto read_bounded = [&](const char* key, double min_value, double max_value) -> std::optional<double> {
        if (!t.has(key)) return std::nullopt;
        const Value value = t[key];
        auto x = value.number(key, NonFinite::rejected);
        if (!x) return std::nullopt;
        if (*x < min_value || *x > max_value) {
            value.fail(std::string(key) + " must be in [" + format_number(min_value) + ", " +
                       format_number(max_value) + "], found " + format_number(*x));
            return std::nullopt;
        }
        return x;
    };
    tolerances.k_pos = read_bounded("k_pos", 1, 1e6);
    tolerances.t_abs = read_bounded("t_abs", 0, 1e30);
    tolerances.bary_abs = read_bounded("bary_abs", 0, 1);
    if (t.has("strict"))
        if (auto x = t["strict"].boolean("strict")) tolerances.strict = *x;
}

// check.any_hit_log_capacity: entries of each ray's invocation log, 1 to 1024; only with the
// any_hit_log probe, which is the only one that has a log.
void read_log_capacity(const Value& v, Check& c) {
    if (!v.has("any_hit_log_capacity")) return;
    const Value& x = v["any_hit_log_capacity"];
    if (auto n = x.u32("any_hit_log_capacity", 1, 1024, "each entry is 16 bytes per ray")) {
        if (std::find(c.probes.begin(), c.probes.end(), ProbeSet::any_hit_log) == c.probes.end())
            x.fail("any_hit_log_capacity sizes the any_hit_log probe's log, but check.probes lacks \"any_hit_log\"");
        else
            c.any_hit_log_capacity = *n;
    }
}

}  // namespace

void read_sbt(CaseBuilder& b, const Value& v) {
    if (!check_object(v, "sbt", "the shader binding table")) return;
    ShaderBindingTable& sbt = b.result.sbt;
    if (v.has("hit_groups")) {
        sbt.hit_groups.clear();
        v["hit_groups"].for_each_element("hit_groups (an array of hit group objects)", [&](const Value& h) {
            sbt.hit_groups.push_back(read_hit_group(h));
        });
    }
    if (v.has("miss_shaders"))
        if (auto x = v["miss_shaders"].u32("miss_shaders", 1, 65536, "miss_index has 16 bits"))
            sbt.miss_shaders = *x;
}

void read_check(CaseBuilder& b, const Value& v) {
    if (!check_object(v, "check", "the check section")) return;
    Check& c = b.result.check;
    if (v.has("probes")) {
        if (auto list = v["probes"].enumerators("probe set", probe_names)) {
            c.probes.clear();
            for (auto p : *list) c.probes.push_back(static_cast<ProbeSet>(p));
            if (c.probes.empty()) v["probes"].fail("probes must name at least one probe set");
        }
    }
    if (v.has("apis")) {
        if (auto list = v["apis"].enumerators("api", api_names)) {
            c.apis.clear();
            for (auto a : *list) c.apis.push_back(static_cast<Api>(a));
            if (c.apis.empty()) v["apis"].fail("apis must name at least one of pipeline, ray_query, ray_query@<stage>");
        }
    }
    if (v.has("timed")) {
        if (auto list = v["timed"].enumerators("metric", metric_names))
            for (auto m : *list) c.timed.push_back(static_cast<Metric>(m));
    }
    if (v.has("query_readback")) {
        if (auto list = v["query_readback"].enumerators("structure query", structure_query_names)) {
            for (auto q : *list) c.query_readback.push_back(static_cast<StructureQuery>(q));
            if (c.query_readback.empty()) v["query_readback"].fail("query_readback must name at least one query");
        }
    }
    if (v.has("reference_sample"))
        if (auto x = v["reference_sample"].u32("reference_sample", 1)) c.reference_sample = *x;
    if (v.has("tolerances")) read_tolerances(v["tolerances"], c.tolerances);
    if (v.has("isolated_timings"))
        if (auto x = v["isolated_timings"].boolean("isolated_timings")) c.isolated_timings = *x;
    if (v.has("regression_threshold"))
        if (auto x = v["regression_threshold"].number("regression_threshold", NonFinite::rejected)) {
            if (*x > 0 && *x <= 10)
                c.regression_threshold = *x;
            else
                v["regression_threshold"].fail("regression_threshold is a relative change in (0, 10] (0.05 is 5%)");
        }
    read_log_capacity(v, c);
}

namespace {

// A series' precision class: per field a threshold in ulps, finite and > 0.
bool read_precision(const Value& v, PrecisionThresholds& out) {
    if (!check_object(v, "precision_ulps", "the precision thresholds in ulps")) return false;
    bool ok = true;
    for (const PrecisionField field : precision_fields) {
        const std::string name(to_string(field));
        if (!v.has(name)) continue;
        const auto x = v[name].number(name, NonFinite::rejected);
        if (x && std::isfinite(*x) && *x > 0) {
            out.of(field) = *x;
        } else {
            if (x) v[name].fail(name + " is a threshold in ulps, finite and > 0, found " + format_number(*x));
            ok = false;
        }
    }
    return ok;
}

}  // namespace

// A stress point: the series it belongs to (a name) and its finite x.
void read_stress(CaseBuilder& b, const Value& v) {
    if (!check_object(v, "stress", "the stress point")) return;
    StressPoint point;
    bool ok = true;
    if (!v.has("series")) {
        v.fail("the stress point needs \"series\" (the name of the series it belongs to)");
        ok = false;
    } else if (auto series = read_name(v["series"], "the stress series")) {
        point.series = *series;
    } else {
        ok = false;
    }
    if (!v.has("x")) {
        v.fail("the stress point needs \"x\" (its position along the series)");
        ok = false;
    } else if (auto x = v["x"].number("x", NonFinite::rejected)) {
        if (!std::isfinite(*x)) {
            v["x"].fail("x must be finite, found " + format_number(*x));
            ok = false;
        } else {
            point.x = *x;
        }
    } else {
        ok = false;
    }
    if (v.has("precision_ulps")) ok = read_precision(v["precision_ulps"], point.precision_ulps) && ok;
    if (ok) b.result.stress = point;
}

}  // namespace asb::model::load
