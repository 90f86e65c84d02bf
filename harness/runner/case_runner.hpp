// Runs one case on a device: scene -> builds -> probes -> reference -> comparison ->
// verdict, timings and ledger. The only stage that sees every other stage.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "model/case_model.hpp"
#include "runner/device_pool.hpp"
#include "runner/run_result.hpp"

namespace asb::runner {

struct RunOptions {
    double target_relative_error = 0.02;
    double time_budget_seconds = 2.0;  // per timed metric
    uint32_t warmups = 1;
    bool strict = false;
    uint32_t max_mismatches = 20;
    std::filesystem::path cache_dir;  // reference results and pipeline cache; empty: no disk cache
    // Test hook: corrupt what the device is given (instance 0's transform gets +1 in x) so the
    // comparison must fail. Never set by shipped cases.
    bool corrupt_device_instance_transform = false;
};

CaseResult run_case(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                    const RunOptions& options);

// The features a case needs from the device; fills `missing` with what the device lacks.
vk::DeviceFeatures needed_features(const model::Case& c, const vk::Capabilities& caps, std::string& missing);

}  // namespace asb::runner
