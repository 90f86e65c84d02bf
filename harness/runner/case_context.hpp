// What the steps of one case share while it runs (runner/case_steps.hpp): the case and its scene,
// the device session and its acceleration-structure builder, the options, and the result being
// filled. Each step reads what earlier steps made and adds to the result; none records Vulkan
// commands itself (the builder and the tracer do).
#pragma once

#include <memory>
#include <string>

#include "measure/repeat.hpp"
#include "model/case_model.hpp"
#include "result/run_result.hpp"
#include "runner/case_runner.hpp"
#include "runner/device_pool.hpp"
#include "scene/scene.hpp"
#include "vulkan/as_builder.hpp"

namespace asb::runner {

struct CaseContext {
    CaseContext(const model::Case& c_, const scene::Scene& scene_, DeviceSession& session_,
                const RunOptions& options_, result::CaseResult& result_)
        : c(c_),
          scene(scene_),
          session(session_),
          device(session_.device),
          options(options_),
          result(result_),
          ledger(result_.ledger),
          builder(session_.device, session_.commands, session_.scratch) {}

    const model::Case& c;
    const scene::Scene& scene;
    DeviceSession& session;
    vk::Device& device;
    const RunOptions& options;
    result::CaseResult& result;
    result::WorkLedger& ledger;
    vk::AsBuilder builder;
    double device_seconds = 0;  // timed device work, summed into the result at the end
    // The buffer the structures with `shared_buffer` lie in, filled with garbage first, and the
    // offset of the next one (runner/step_structures.cpp).
    std::shared_ptr<vk::Buffer> shared_structures;
    VkDeviceSize shared_next = 0;

    bool timed(model::Metric metric) const;

    // Times `metric` through `command` (runner/metric_timing.cpp): in the steady state, and also
    // isolated when the case asks for it (stored as "isolated:<metric>"). Stores the timings in the
    // result, adds the time spent to device_seconds and returns the steady median (0 when none).
    double time_metric(const std::string& metric, const vk::RepeatedCommand& command);
    // The same for work measured from outside the builder: a trace, or (device_work false: not
    // added to device_seconds, never isolated) the CPU reference.
    double time_metric(const std::string& metric, const measure::Submit& submit,
                       const measure::PlainLoop& plain_loop, bool device_work = true);
    // One measurement of a step the case does not time: stored as a "single" timing.
    void record_single(const std::string& metric, double device_seconds_, double cpu_seconds);
};

// The builder's repetitions as the measure stage's submissions.
measure::Submit submit_of(vk::AsBuilder& builder, const vk::RepeatedCommand& command);
measure::Submission submission_of(const vk::RepetitionTimes& times);

}  // namespace asb::runner
