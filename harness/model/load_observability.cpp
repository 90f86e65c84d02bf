// Warnings, not errors: a case whose `check` cannot observe what its flags ask for (cases/README.md,
// "Which probe a rule needs"; docs/oracle.md, "Probes and the rules they observe"). The case is
// valid and runs; the warning says which probe set to add.
#include <algorithm>

#include "model/load_context.hpp"

namespace asb::model::load {

namespace {

bool has_probe(const Case& c, ProbeSet probe) {
    return std::find(c.check.probes.begin(), c.check.probes.end(), probe) != c.check.probes.end();
}

void warn(CaseBuilder& b, const Origin& origin, std::string_view sub_pointer, std::string message) {
    if (origin.source == nullptr) return;
    const std::string pointer = origin.pointer + std::string(sub_pointer);
    b.warnings.push_back(io::json::Problem{origin.source->label, origin.source->document.position_of(pointer), pointer,
                                           std::move(message)});
}

}  // namespace

void check_observability(CaseBuilder& b) {
    const Case& c = b.result;
    if (has_probe(c, ProbeSet::any_hit_log)) return;
    const bool any_hit = std::any_of(c.sbt.hit_groups.begin(), c.sbt.hit_groups.end(),
                                     [](const HitGroup& g) { return g.any_hit; });
    // An any-hit that ignores lets traversal go on past every candidate, so that two triangles
    // reporting one point of a shared edge or vertex both run it: the double hit of R2.1, which
    // only the log's list of primitives shows (the counts allow it: the reference cannot tell
    // how many of the may-run candidates a driver reports).
    for (std::size_t i = 0; i < c.sbt.hit_groups.size(); ++i) {
        const HitGroup& g = c.sbt.hit_groups[i];
        if (!g.any_hit || (g.any_hit_action != AnyHitAction::ignore && g.any_hit_action != AnyHitAction::ignore_even_primitives))
            continue;
        warn(b, Origin{b.sources.front().get(), "/sbt/hit_groups/" + std::to_string(i), true}, "/any_hit_action",
             "an any-hit that ignores sees every candidate, but check.probes lacks \"any_hit_log\", the only "
             "probe that sees a double hit on a shared edge or vertex (R2.1) (add \"any_hit_log\" to "
             "check.probes)");
    }
    if (!any_hit) return;
    for (std::size_t i = 0; i < c.geometries.size() && i < b.geometry_origins.size(); ++i)
        if (c.geometries[i].flags & geometry_flag::no_duplicate_any_hit)
            warn(b, b.geometry_origins[i], "/flags",
                 "the geometry flag no_duplicate_any_hit asks that each primitive's any-hit run at most once "
                 "(R5.3), but check.probes lacks \"any_hit_log\": the any-hit count allows a duplicate on one "
                 "primitive in place of a may-run one on another, the log does not (add \"any_hit_log\" to "
                 "check.probes)");
}

}  // namespace asb::model::load
