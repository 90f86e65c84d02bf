#include "fuzz/campaign.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <string_view>

namespace asb::fuzz {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// A wrong committed outcome (R5.5): the device missed, or committed a primitive (or a hit) the
// reference does not accept. A build that makes its triangles from the wrong vertices (lavapipe's
// firstVertex applied twice) shows any of these, depending only on where the wrong triangles land
// beside the ray, so for a known bug they are one symptom; the features keep bugs apart.
bool wrong_committed_outcome(const Symptom& s) {
    return (s.rule == "R5.5 miss" && s.stage == "record" && s.field == "outcome") ||
           (s.rule == "R5.5 closest hit" && s.field == "primitive");
}

bool same_bug_symptom(const Symptom& a, const Symptom& b) {
    // The API is left out: a known case traced through both APIs shows the bug in both.
    if (a.verdict != b.verdict) return false;
    if (wrong_committed_outcome(a) && wrong_committed_outcome(b)) return true;
    return a.rule == b.rule && a.stage == b.stage && a.field == b.field && a.outcome == b.outcome;
}

// The failing rays of a result that show the symptom, as the shrinker's hint.
std::vector<std::pair<std::string, uint32_t>> failing_rays(const result::CaseResult& r, const Symptom& s) {
    std::vector<std::pair<std::string, uint32_t>> out;
    for (const auto& b : r.batches)
        for (const auto& m : b.first_mismatches) {
            if (m.severity != compare::Severity::failure || m.rule != s.rule || m.field != s.field) continue;
            std::string name = b.batch;
            if (name.ends_with(" [ray_query]")) name.resize(name.size() - std::string_view(" [ray_query]").size());
            if (std::find(out.begin(), out.end(), std::pair{name, m.ray}) == out.end()) out.emplace_back(name, m.ray);
            if (out.size() >= 4) return out;
        }
    return out;
}

// The reproducer's name and description say where it came from.
model::Case named_reproducer(model::Case c, uint64_t seed) {
    c.name = "fuzz.seed_" + std::to_string(seed);
    c.description = "Shrunk by asbench fuzz from the case of seed " + std::to_string(seed) + ".";
    c.tags = {"fuzz"};
    return c;
}

}  // namespace

std::set<std::string> distinctive_features(const std::set<std::string>& features) {
    static constexpr std::array<std::string_view, 25> prefixes{
        "vertex_format:", "indexed", "index_type:", "first_vertex", "primitive_offset", "primitive_count", "vertex_stride",
        "geometry_transform", "transform_offset", "aabb", "inactive_primitive", "compaction", "serialization",
        "update", "tlas_frames:", "build_flag:", "geometry_flag:", "instance_flag:", "ray_flag:", "pipeline_flag:",
        "any_hit:", "no_closest_hit", "null_instance", "instance_transform:mirrored", "instance_transform:far"};
    std::set<std::string> out;
    for (const auto& f : features)
        for (auto p : prefixes)
            if (f.starts_with(p)) out.insert(f);
    return out;
}

std::optional<std::string> match_known(const Signature& signature, const std::vector<KnownFailure>& known) {
    const auto needed = distinctive_features(signature.features);
    for (const auto& k : known) {
        const bool symptom = std::any_of(k.symptoms.begin(), k.symptoms.end(),
                                         [&](const Symptom& s) { return same_bug_symptom(s, signature.symptom); });
        if (symptom && std::includes(k.features.begin(), k.features.end(), needed.begin(), needed.end()))
            return k.case_name;
    }
    return std::nullopt;
}

std::vector<Symptom> symptoms_of(const result::CaseResult& r) {
    std::vector<Symptom> out;
    const auto first = symptom_of(r);
    if (!first) return out;
    out.push_back(*first);
    for (const auto& b : r.batches)
        for (const auto& m : b.first_mismatches) {
            if (m.severity != compare::Severity::failure) continue;
            result::CaseResult one = r;
            one.batches = {b};
            one.batches[0].first_mismatches = {m};
            if (auto s = symptom_of(one); s && std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
        }
    return out;
}

CampaignResult run_campaign(const CampaignOptions& o, const CaseRunner& runner, const std::function<bool()>& interrupted) {
    const auto start = Clock::now();
    auto log = [&](const std::string& line) {
        if (o.log) o.log(line);
    };
    auto stop = [&] { return interrupted && interrupted(); };
    // With a case count the campaign is deterministic: no deadline anywhere.
    const bool timed = o.max_cases == 0;
    auto out_of_time = [&] { return timed && since(start) >= o.seconds; };
    CampaignResult out;
    out.first_seed = o.seed;
    uint64_t next_seed = o.seed;
    while (!stop() && !out_of_time() && (timed || out.cases_run < o.max_cases)) {
        size_t n = o.batch;
        if (!timed) n = static_cast<size_t>(std::min<uint64_t>(n, o.max_cases - out.cases_run));
        std::vector<model::Case> cases;
        for (size_t i = 0; i < n; ++i) cases.push_back(generate_case(next_seed + i, o.generate));
        next_seed += n;
        const auto results = runner(cases, {});
        for (size_t i = 0; i < results.size() && i < cases.size(); ++i) {
            const auto& r = results[i];
            ++out.cases_run;
            for (const auto& b : r.batches) out.rays_checked += b.rays_checked;
            if (r.verdict == result::Verdict::skipped) ++out.cases_skipped;
            const auto symptom = symptom_of(r);
            if (!symptom) continue;
            ++out.cases_failed;
            const auto features = case_features(cases[i]);
            auto same = std::find_if(out.findings.begin(), out.findings.end(), [&](const Finding& f) {
                return f.signature.symptom == *symptom &&
                       std::includes(features.begin(), features.end(), f.signature.features.begin(),
                                     f.signature.features.end());
            });
            if (same != out.findings.end()) {
                ++same->occurrences;
                if (same->seeds.size() < 20) same->seeds.push_back(next_seed - n + i);
                continue;
            }
            Finding f;
            f.seed = next_seed - n + i;
            f.original = cases[i];
            f.before = case_counts(cases[i]);
            f.found_after_seconds = since(start);
            f.cases_before = out.cases_run - 1;
            f.seeds = {f.seed};
            log("seed " + std::to_string(f.seed) + ": " + to_string(*symptom) + "; shrinking");
            const auto shrink_start = Clock::now();
            ShrinkOptions shrink = o.shrink;
            shrink.failing_rays = failing_rays(r, *symptom);
            const Judge judge = [&](const std::vector<model::Case>& candidates) {
                std::vector<bool> verdicts(candidates.size(), false);
                if (stop() || out_of_time()) return verdicts;
                const auto judged = runner(candidates, [&](const result::CaseResult& c) { return shows(c, *symptom); });
                for (size_t k = 0; k < judged.size() && k < verdicts.size(); ++k) verdicts[k] = shows(judged[k], *symptom);
                return verdicts;
            };
            f.reproducer = named_reproducer(fuzz::shrink(cases[i], judge, shrink, f.shrink), f.seed);
            f.shrink_seconds = since(shrink_start);
            f.after = case_counts(f.reproducer);
            const auto rerun = runner({f.reproducer}, {});
            if (!rerun.empty()) f.reproducer_result = rerun[0];
            f.signature = {*symptom, case_features(f.reproducer)};
            // Another way into a bug already found: the same symptom, and one reproducer needs all
            // the other needs (a translation the first one kept is not a second bug). The smaller
            // reproducer stays.
            auto merged = std::find_if(out.findings.begin(), out.findings.end(), [&](const Finding& g) {
                const auto& a = g.signature.features;
                const auto& b = f.signature.features;
                return g.signature.symptom == f.signature.symptom &&
                       (std::includes(a.begin(), a.end(), b.begin(), b.end()) ||
                        std::includes(b.begin(), b.end(), a.begin(), a.end()));
            });
            if (merged != out.findings.end()) {
                ++merged->occurrences;
                if (merged->seeds.size() < 20) merged->seeds.push_back(f.seed);
                if (f.signature.features.size() < merged->signature.features.size()) {
                    merged->signature = f.signature;
                    merged->reproducer = f.reproducer;
                    merged->reproducer_result = f.reproducer_result;
                    merged->after = f.after;
                }
                continue;
            }
            f.known_as = match_known(f.signature, o.known);
            log("seed " + std::to_string(f.seed) + ": shrunk in " + std::to_string(f.shrink.candidates_judged) +
                " candidates to " + std::to_string(f.after.instances) + " instance(s), " +
                std::to_string(f.after.primitives) + " primitive(s), " + std::to_string(f.after.rays) + " ray(s)" +
                (f.known_as ? "; known: " + *f.known_as : "; new"));
            out.findings.push_back(std::move(f));
        }
    }
    out.complete = !stop();
    out.seconds = since(start);
    return out;
}

}  // namespace asb::fuzz
