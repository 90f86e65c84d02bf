// What the test-only binary asbench_testing injects into a run, and the shipped asbench does not:
// the seam is the link (test_hooks_environment.cpp or test_hooks_none.cpp), so no fault injection
// is reachable in the shipped binary.
#pragma once

#include <functional>
#include <vector>

#include "model/case_model.hpp"
#include "probes/record.hpp"
#include "scene/scene.hpp"

namespace asb::isolation {

struct TestHooks {
    // In the worker, before a case runs (asbench_testing: raise SIGSEGV, hang, exhaust memory).
    std::function<void(const model::Case&)> before_case;
    // The instances as the device gets them (asbench_testing: instance 0 shifted, so that the
    // comparison with the reference must fail).
    std::function<void(std::vector<scene::Instance>&)> tamper_device_instances;
    // What the device recorded (asbench_testing: ray 0 of every batch made wrong).
    std::function<void(probes::BatchRecords&)> tamper_device_records;
    // The per-ray arguments the device traces with (asbench_testing: one ray's miss index, cull
    // mask or SBT offset with its lowest bit flipped).
    std::function<void(scene::RayBatch&)> tamper_device_arguments;
};

TestHooks test_hooks();

}  // namespace asb::isolation
