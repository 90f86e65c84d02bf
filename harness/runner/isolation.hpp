// Process isolation for `asbench run`: each case runs in a freshly forked worker process that
// creates its own Vulkan instance and device, runs runner::run_case and sends its CaseResult back
// over a pipe as results.json text (report::results_to_json of a one-case RunResult). The parent
// loads no Vulkan driver. A worker killed by a signal becomes verdict crashed, one that outlives
// its per-case timeout is killed with its whole process group and becomes timed_out, and a worker
// that runs out of memory says so in its reason; the run goes on.
//
// Why a fork per case and not a persistent worker: a crash or a corrupted driver state never
// leaks into the next case, and nothing has to decide whether a surviving worker is still
// trustworthy. The cost is one instance + device creation per case (tens of milliseconds on
// lavapipe) and that sharing of identical BLASes by content hash (DeviceSession::blas_by_content)
// only works within a case; the disk caches (pipelines, reference results) still carry across.
// `--no-isolation` runs every case in one process, with the sharing, for debugging.
#pragma once

#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "runner/case_runner.hpp"
#include "runner/run_result.hpp"

namespace asb::scene {
struct Scene;
}

namespace asb::runner {

// The work a case asks for, once its scene is known; the timeout grows with it.
struct CaseSize {
    uint64_t primitive_builds = 0;  // primitives (triangles, AABBs, instances) summed over every build
    uint64_t ray_traces = 0;        // rays summed over every traced scene state
    uint32_t timed_metrics = 0;     // metrics measured repeatedly, each up to the time budget
    uint32_t pipelines = 0;         // distinct pipeline flag sets (one compile each)
};

CaseSize case_size(const model::Case& c, const scene::Scene& s);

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

// Test hooks, read from the environment, never set by shipped cases: the worker of the case so
// named raises SIGSEGV (ASBENCH_TEST_CRASH_CASE), sleeps forever (ASBENCH_TEST_HANG_CASE), or
// allocates under a lowered address-space limit until std::bad_alloc (ASBENCH_TEST_OOM_CASE).
// They act only in worker processes.
struct TestHooks {
    std::string crash_case, hang_case, oom_case;
    static TestHooks from_environment();
};

struct WorkerOptions {
    bool validation = false;
    std::string device_selector;
    std::filesystem::path cache_dir, spirv_dir;
    RunOptions run;
    TimeoutPolicy timeouts;
    TestHooks hooks;
};

DeviceIdentity identity_of(const vk::Capabilities& caps);

struct DeviceProbe {
    DeviceIdentity identity;
    bool is_cpu = false;
};

// Opens the device in a worker process and reports which one it is, so that the parent never
// loads the driver. Throws std::runtime_error with the worker's reason when no device fits.
DeviceProbe probe_device_in_worker(const WorkerOptions& options);

struct IsolatedCase {
    CaseResult result;
    bool interrupted = false;    // the run was interrupted while the case ran: it counts as not run
    double timeout_seconds = 0;  // the timeout that applied last
};

// Runs one case in a worker. `stop_requested` (set by a signal handler, non-zero: the signal) is
// watched while the worker runs: the worker is killed and the case recorded as not run. SIGINT and
// SIGTERM are blocked while waiting and delivered only inside the wait, so none is lost. `tick` is
// called about once a second while the worker runs (progress redraw); it may be empty.
IsolatedCase run_case_in_worker(const model::Case& c, const std::filesystem::path& case_path,
                                const WorkerOptions& options,
                                const volatile std::sig_atomic_t& stop_requested,
                                const std::function<void()>& tick);

// run_case with every exception turned into verdict error, out-of-memory conditions
// (std::bad_alloc, VK_ERROR_OUT_OF_*_MEMORY) named as such; validation messages drained into
// the result. Used in workers and with --no-isolation.
CaseResult run_case_guarded(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                            const RunOptions& options);

// "SIGSEGV (Segmentation fault)".
std::string describe_signal(int signal_number);

}  // namespace asb::runner
