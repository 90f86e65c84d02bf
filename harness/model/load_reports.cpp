// The reports of custom procedural geometry ("shape": "reports", AabbShape::reports): per
// primitive, an ordered list of {t, hit_kind, after_any_hit} that the intersection probe issues.
#include <cmath>

#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

namespace {

constexpr NamedValue after_any_hit_names[] = {{"accept", static_cast<uint32_t>(AnyHitAction::accept)},
                                              {"ignore", static_cast<uint32_t>(AnyHitAction::ignore)},
                                              {"terminate", static_cast<uint32_t>(AnyHitAction::terminate)}};

std::optional<ProceduralReport> read_report(const Value& v) {
    if (!check_object(v, "procedural_report", "a report {t, hit_kind, after_any_hit}")) return std::nullopt;
    ProceduralReport r;
    bool ok = true;
    if (!v.has("t")) {
        v.fail("a report needs \"t\" (the hit t it reports)");
        ok = false;
    } else if (auto t = v["t"].float32("t", NonFinite::rejected)) {
        r.t = *t;
    } else {
        ok = false;
    }
    if (v.has("hit_kind")) {
        if (auto k = v["hit_kind"].u32("hit_kind", 0, 255, "the probes carry 8-bit hit kinds"))
            r.hit_kind = *k;
        else
            ok = false;
    }
    if (v.has("after_any_hit")) {
        if (auto a = v["after_any_hit"].enumerator("any-hit action", after_any_hit_names))
            r.after_any_hit = static_cast<AnyHitAction>(*a);
        else
            ok = false;
    }
    if (!ok) return std::nullopt;
    return r;
}

}  // namespace

bool read_reports(const Value& v, AabbGeometry& a) {
    bool ok = true;
    v.for_each_element("reports (an array: per primitive, or one for all, an array of reports)",
                       [&](const Value& list) {
                           std::vector<ProceduralReport> reports;
                           list.for_each_element("a primitive's reports (an array of {t, hit_kind})",
                                                 [&](const Value& r) {
                                                     if (auto report = read_report(r))
                                                         reports.push_back(*report);
                                                     else
                                                         ok = false;
                                                 });
                           a.reports.push_back(std::move(reports));
                       });
    if (!v.json().is_array()) ok = false;
    return ok;
}

void check_reports(const Origin& o, const AabbGeometry& a) {
    if (a.shape != AabbShape::reports) {
        if (!a.reports.empty())
            o.fail("/reports", "reports are issued only by \"shape\": \"reports\" (or leave shape out)");
        return;
    }
    if (a.reports.empty()) {
        o.fail("/shape", "\"shape\": \"reports\" needs \"reports\": one list per box, or one list for all");
        return;
    }
    const auto* boxes = std::get_if<std::vector<Aabb>>(&a.source);
    if (a.reports.size() == 1) return;
    if (!boxes)
        o.fail("/reports", "generated boxes take one list of reports, which every box issues; found " +
                               std::to_string(a.reports.size()));
    else if (a.reports.size() != boxes->size())
        o.fail("/reports", "there are " + std::to_string(a.reports.size()) + " report lists for " +
                               std::to_string(boxes->size()) + " boxes: give one per box, or one for all");
}

}  // namespace asb::model::load
