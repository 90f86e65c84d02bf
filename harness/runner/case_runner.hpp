// Runs one case on a device: scene -> builds -> probes -> reference -> comparison ->
// verdict, timings and ledger. The only stage that sees every other stage.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "measure/repeat.hpp"
#include "model/case_model.hpp"
#include "runner/device_pool.hpp"
#include "result/run_result.hpp"

#include "scene/scene.hpp"

namespace asb::runner {

using result::CaseResult;
using result::DeviceIdentity;
using result::RunResult;
using result::Verdict;

// Measures one timed metric ("blas_build:<blas>", "tlas_build", "trace:<batch>", ...) given
// submissions of its repetitions and the plain loop of the same command (empty for the CPU
// reference); the default is the steady state (measure::measure_steady).
using MetricMeasurer = std::function<measure::TimingStats(const std::string& metric, const measure::Submit& submit,
                                                          const measure::PlainLoop& plain_loop)>;

struct RunOptions {
    double target_relative_error = 0.02;
    double time_budget_seconds = 2.0;  // per timed metric
    // The least warm-up of each steady-state timing (RepeatOptions::min_warmup_seconds); negative:
    // the device class's default (measure::default_min_warmup_seconds).
    double min_warmup_seconds = -1;
    // check.isolated_timings: the device idles this long before each isolated repetition.
    double isolation_idle_seconds = 0.2;
    bool strict = false;
    // An optional input (model::MeshFile::optional) that is absent fails its case instead of
    // skipping it (CI machines that must run everything).
    bool require_all = false;
    uint32_t max_mismatches = 20;
    // --memory-limit-mib: a case whose memory estimate (device and host together) is larger is
    // skipped with the estimate; 0: only the device's heap and the host's available memory limit.
    uint64_t memory_limit_bytes = 0;
    std::filesystem::path cache_dir;  // reference results and pipeline cache; empty: no disk cache
    // Changes the instances the device is given, never the reference's (the test binary's hook
    // shifts instance 0 so that the comparison must fail; isolation/test_hooks.hpp). Empty: none.
    std::function<void(std::vector<scene::Instance>&)> tamper_device_instances;
    // Changes what the device recorded, before the comparison (the test binary's hook makes ray 0
    // of every batch wrong: a stated expectation must then fail with the reference). Empty: none.
    std::function<void(probes::BatchRecords&)> tamper_device_records;
    // Changes the per-ray arguments the device traces a batch with, never the reference's (the test
    // binary's hook gives one ray another miss index, cull mask or SBT offset). Empty: none.
    std::function<void(scene::RayBatch&)> tamper_device_arguments;
    MetricMeasurer measure;  // empty: the steady state with the options above
};

// The repetition options of a timing on a device of that class, from the run's options: the one
// place that turns RunOptions into measure::RepeatOptions (the steady state, the isolated figure,
// the A/B worker and asbench_benchmark use it).
measure::RepeatOptions repeat_options(const RunOptions& options, bool device_is_cpu);

// A case's result before it ran: its name, file, tier, tags and load warnings (the verdict is
// error until someone sets it). run_case starts from it, and so does a worker that reports a case
// it could not run.
CaseResult shell_result(const model::Case& c, const std::filesystem::path& case_path);

// The names of the metrics a case times, as run_case will pass them to the measurer (the
// ray-query traces only where the device has ray query).
std::vector<std::string> timed_metric_names(const model::Case& c);

// `scene_built`, where given, is called once with the case's scene as soon as it is built, before
// any device work (the isolated worker reports the case's size from it).
CaseResult run_case(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                    const RunOptions& options,
                    const std::function<void(const scene::Scene&)>& scene_built = {});

// The features a case needs from the device; fills `missing` with what the device lacks.
vk::DeviceFeatures needed_features(const model::Case& c, const vk::Capabilities& caps, std::string& missing);

}  // namespace asb::runner
