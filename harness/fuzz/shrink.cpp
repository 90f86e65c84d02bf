// The greedy shrinking loop (shrink.hpp): judge the simplifications of the current case in
// chunks, take the first that still fails, start again from it; stop when none does.
#include "fuzz/shrink.hpp"

#include "fuzz/geometry_math.hpp"
#include "fuzz/signature.hpp"
#include "model/case_loader.hpp"
#include "model/case_writer.hpp"

namespace asb::fuzz {

std::vector<model::Case> shrink_candidates_for(const model::Case& c, const ShrinkOptions* options);

CaseCounts case_counts(const model::Case& c) {
    CaseCounts n;
    n.instances = c.tlas.instances.size();
    n.blases = c.blases.size();
    n.geometries = c.geometries.size();
    for (const auto& g : c.geometries) n.primitives += primitives_built(g);
    n.batches = c.ray_batches.size();
    for (const auto& b : c.ray_batches)
        if (const auto* rays = std::get_if<std::vector<model::Ray>>(&b.rays)) n.rays += rays->size();
    return n;
}

bool loads_back(const model::Case& c) {
    const auto loaded = model::load_case_text(model::case_to_json_text(c), c.file.empty() ? c.name : c.file, ".");
    return loaded.value.has_value();
}

std::pair<size_t, size_t> case_complexity(const model::Case& c) {
    const CaseCounts n = case_counts(c);
    const size_t structure = 8 * (n.instances + n.blases + n.geometries + n.batches) + 4 * (n.primitives + n.rays) +
                             c.sbt.hit_groups.size() + c.sbt.miss_shaders + case_features(c).size();
    return {structure, model::case_to_json_text(c).size()};
}

std::vector<model::Case> shrink_candidates(const model::Case& c) {
    const auto limit = case_complexity(c);
    std::vector<model::Case> out;
    for (auto& candidate : shrink_candidates_for(c, nullptr))
        if (case_complexity(candidate) < limit && loads_back(candidate)) out.push_back(std::move(candidate));
    return out;
}

model::Case shrink(const model::Case& failing, const Judge& judge, const ShrinkOptions& options, ShrinkStats& stats) {
    model::Case current = failing;
    bool first_round = true;
    for (;;) {
        const auto limit = case_complexity(current);
        // The failing rays alone are tried only in the first round (ray indices change after it).
        auto all = shrink_candidates_for(current, first_round ? &options : nullptr);
        first_round = false;
        bool stepped = false;
        std::vector<model::Case> chunk;
        auto judge_chunk = [&]() {
            if (chunk.empty()) return;
            ++stats.judge_calls;
            stats.candidates_judged += chunk.size();
            const auto verdicts = judge(chunk);
            for (size_t i = 0; i < chunk.size() && i < verdicts.size(); ++i)
                if (verdicts[i]) {
                    current = std::move(chunk[i]);
                    ++stats.steps_taken;
                    stepped = true;
                    break;
                }
            chunk.clear();
        };
        for (auto& candidate : all) {
            if (stats.candidates_judged + chunk.size() >= options.max_candidates) {
                stats.budget_exhausted = true;
                break;
            }
            if (!(case_complexity(candidate) < limit) || !loads_back(candidate)) continue;
            chunk.push_back(std::move(candidate));
            if (chunk.size() >= options.chunk) judge_chunk();
            if (stepped) break;
        }
        if (!stepped) judge_chunk();
        if (!stepped) return current;
    }
}

}  // namespace asb::fuzz
