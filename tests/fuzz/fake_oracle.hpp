// Fake bugs for the shrinker and campaign tests: a "device" that fails a case by its content, as
// the real comparison would report it.
#pragma once

#include <algorithm>

#include "fuzz/geometry_math.hpp"
#include "fuzz/shrink.hpp"
#include "result/run_result.hpp"

namespace asb::fuzz_test {

// Whether an instance of the TLAS reaches a geometry for which `bad` holds.
template <typename Bad>
bool instance_reaches(const model::Case& c, Bad&& bad) {
    for (const auto& entry : c.tlas.instances) {
        const auto* instance = std::get_if<model::Instance>(&entry);
        if (!instance || !instance->blas) continue;
        for (const auto& blas : c.blases)
            if (blas.name == *instance->blas)
                for (const auto& name : blas.geometries)
                    for (const auto& g : c.geometries)
                        if (g.name == name && fuzz::primitives_built(g) > 0 && bad(g)) return true;
    }
    return false;
}

// Indexed triangles with firstVertex > 0 (lavapipe's double shift, as a fake).
inline bool first_vertex_bug(const model::Case& c) {
    return instance_reaches(c, [](const model::Geometry& g) {
        const auto* t = std::get_if<model::TriangleGeometry>(&g.data);
        return t && g.range.first_vertex > 0 && t->index_type != model::IndexType::none;
    });
}
// R16G16B16A16_SFLOAT vertices under a geometry transform.
inline bool rgba16_transform_bug(const model::Case& c) {
    return instance_reaches(c, [](const model::Geometry& g) {
        const auto* t = std::get_if<model::TriangleGeometry>(&g.data);
        return t && t->transform && t->vertex_format == model::VertexFormat::r16g16b16a16_sfloat;
    });
}

// The result the comparison gives a case: failed, with one closest-hit miss, where `bug` holds
// and the case has a ray; passed otherwise.
template <typename Bug>
result::CaseResult fake_result(const model::Case& c, Bug&& bug) {
    result::CaseResult r;
    r.name = c.name;
    const auto n = fuzz::case_counts(c);
    compare::BatchVerdict b;
    b.batch = c.ray_batches.empty() ? "none" : c.ray_batches[0].name;
    b.rays = b.rays_checked = n.rays;
    r.verdict = result::Verdict::passed;
    if (bug(c) && n.rays > 0) {
        r.verdict = result::Verdict::failed;
        compare::Mismatch m;
        m.stage = "closest_hit";
        m.field = "primitive";
        m.rule = "R5.5 closest hit";
        m.expected = "primitive 0 at t 4";
        m.observed = "miss";
        b.first_mismatches.push_back(m);
        b.failures = 1;
        b.failures_by_rule[m.rule] = 1;
    }
    r.batches.push_back(b);
    return r;
}

}  // namespace asb::fuzz_test
