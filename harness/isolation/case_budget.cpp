#include "isolation/case_budget.hpp"

#include <set>
#include <sstream>

#include "runner/case_runner.hpp"
#include "scene/scene.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define ASBENCH_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ASBENCH_UNDER_ASAN 1
#endif
#endif

namespace asb::isolation {

CaseSize case_size(const model::Case& c, const scene::Scene& s) {
    CaseSize size;
    uint64_t states = 1 + s.tlas.frames.size();
    uint64_t blas_updates = 0;
    for (const auto& b : s.blases) {
        uint64_t primitives = 0;
        for (const auto& g : b.built.geometries) primitives += g.primitive_count;
        // The first build, then per update step the update and a full rebuild to compare with;
        // compaction and serialization copy the structure once each.
        size.primitive_builds += primitives * (1 + 2 * b.updates.size() + (b.compact ? 1 : 0) + (b.serialize ? 2 : 0));
        blas_updates += b.updates.size();
    }
    states += blas_updates;
    size.primitive_builds += s.tlas.instances.size() * (1 + s.tlas.frames.size() + blas_updates);
    std::set<uint32_t> pipeline_flags;
    for (const auto& batch : s.batches) {
        size.ray_traces += batch.rays.size() * states;
        pipeline_flags.insert(batch.pipeline_flags);
    }
    size.pipelines = static_cast<uint32_t>(pipeline_flags.size());
    // Each timed metric, isolated figures counted twice.
    size.timed_metrics = static_cast<uint32_t>(runner::timed_metric_names(c).size() * (c.check.isolated_timings ? 2 : 1));
    return size;
}

std::string size_text(const CaseSize& s) {
    return "primitive_builds " + std::to_string(s.primitive_builds) + "\nray_traces " + std::to_string(s.ray_traces) +
           "\ntimed_metrics " + std::to_string(s.timed_metrics) + "\npipelines " + std::to_string(s.pipelines) + "\n";
}

std::optional<CaseSize> size_from_text(const std::string& text) {
    std::istringstream in(text);
    CaseSize s;
    std::string key;
    uint64_t value = 0;
    int seen = 0;
    while (in >> key >> value) {
        if (key == "primitive_builds") s.primitive_builds = value, ++seen;
        if (key == "ray_traces") s.ray_traces = value, ++seen;
        if (key == "timed_metrics") s.timed_metrics = static_cast<uint32_t>(value), ++seen;
        if (key == "pipelines") s.pipelines = static_cast<uint32_t>(value), ++seen;
    }
    if (seen != 4) return std::nullopt;
    return s;
}

double case_timeout_seconds(const TimeoutPolicy& p, const std::optional<CaseSize>& size) {
    if (p.fixed_seconds) return *p.fixed_seconds;
    double t = p.base_seconds;
    if (size) {
        t += size->timed_metrics * (p.time_budget_seconds + p.seconds_per_timed_metric);
        t += static_cast<double>(size->primitive_builds) * p.seconds_per_primitive_build;
        t += static_cast<double>(size->ray_traces) * p.seconds_per_ray_trace;
        t += size->pipelines * p.seconds_per_pipeline;
    }
    double slowdown = p.slowdown;
#ifdef ASBENCH_UNDER_ASAN
    slowdown *= 3;  // the harness itself runs instrumented
#endif
    return t * slowdown;
}

}  // namespace asb::isolation
