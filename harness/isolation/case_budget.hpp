// How long a case's worker may run: the work a case asks for, once its scene is known, and the
// timeout that grows with it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "model/case_model.hpp"

namespace asb::scene {
struct Scene;
}

namespace asb::isolation {

struct CaseSize {
    uint64_t primitive_builds = 0;  // primitives (triangles, AABBs, instances) summed over every build
    uint64_t ray_traces = 0;        // rays summed over every traced scene state
    uint32_t timed_metrics = 0;     // metrics measured repeatedly, each up to the time budget
    uint32_t pipelines = 0;         // distinct pipeline flag sets (one compile each)
};

CaseSize case_size(const model::Case& c, const scene::Scene& s);
// As the worker sends it on its socket, and back.
std::string size_text(const CaseSize& s);
std::optional<CaseSize> size_from_text(const std::string& text);

// Per-case timeout: base + time budget per timed metric + terms for builds, rays and pipeline
// compiles, all times `slowdown` (validation layers, sanitizers). Generous on purpose: it exists to
// catch hangs, not slowness.
struct TimeoutPolicy {
    double base_seconds = 60;
    double seconds_per_timed_metric = 10;  // on top of the time budget, for one slow repetition
    double time_budget_seconds = 2;        // RunOptions::time_budget_seconds
    double seconds_per_primitive_build = 20e-6;
    double seconds_per_ray_trace = 50e-6;
    double seconds_per_pipeline = 20;
    double slowdown = 1;
    std::optional<double> fixed_seconds;  // --case-timeout: this, whatever the case
};

// Before the worker has reported the case's size, only the base applies (times slowdown).
double case_timeout_seconds(const TimeoutPolicy& policy, const std::optional<CaseSize>& size);

}  // namespace asb::isolation
