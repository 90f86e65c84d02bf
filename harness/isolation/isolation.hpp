// Process isolation for `asbench run`: cases run in a forked worker process that creates its own
// Vulkan instance and device (one runner::DevicePool) and runs runner::run_case for one case after
// another. The parent first asks it which device it opened (the probe; the pool it creates for
// that serves the cases), then sends it the index of the next case over a socket; the worker
// answers with the case's size (so the timeout can scale) and then its CaseResult as results.json
// text (report::results_to_json of a one-case RunResult). The parent loads no Vulkan driver. A worker
// killed by a signal makes its case crashed, one that outlives the case's timeout is killed with
// its whole process group and makes it timed_out, one that runs out of memory says so in the
// case's reason; each time a NEW worker is started for the cases that remain, and the run goes on.
//
// Why one persistent worker and not a fork per case: creating the instance and device (loading the
// driver) costs about 0.3 s per case, and the device, its pipeline cache, the SPIR-V modules, the
// pipelines shared by key (DeviceSession::ray_tracing_pipelines, ::compute_pipelines) and the
// sharing of identical BLASes by content hash (DeviceSession::blas_by_content) live only as long
// as the process does. A crash, hang or out-of-memory still costs only the case that caused it,
// because the worker is replaced. The trade-off: a case that does NOT crash but leaves the driver
// or device in a bad state (a leaked or corrupted object, a wedged queue, a heap the driver has
// scribbled on) passes that state on to the cases after it in the same worker; their failures
// may then be the earlier case's fault. Run a suspect case alone, or with `--no-isolation` under a
// debugger, to tell. `--no-isolation` runs every case in the parent process, for debugging.
#pragma once

#include <sys/types.h>
#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runner/case_runner.hpp"
#include "result/run_result.hpp"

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

struct IsolatedCase {
    CaseResult result;
    bool interrupted = false;    // the run was interrupted while the case ran: it counts as not run
    double timeout_seconds = 0;  // the timeout that applied last
};

// The persistent worker of a run over `cases` (which must outlive it). It is forked on the first
// probe() or run() (the parent has loaded no driver then, nor ever) and again after a case that
// cost it.
class CaseWorker {
  public:
    CaseWorker(const std::vector<std::pair<std::filesystem::path, model::Case>>& cases,
               const WorkerOptions& options);
    ~CaseWorker();  // a worker still running is killed with its process group
    CaseWorker(const CaseWorker&) = delete;
    CaseWorker& operator=(const CaseWorker&) = delete;

    // Opens the device in the worker (started if none runs) and reports which one it is; the
    // worker keeps it for the cases. Throws std::runtime_error with the worker's reason when no
    // device fits or the worker fails before it names one (the worker is then gone).
    DeviceProbe probe();

    // Runs cases[index] in the worker. `stop_requested` (set by a signal handler, non-zero: the
    // signal) is watched while the case runs: the worker is killed and the case recorded as not
    // run. SIGINT and SIGTERM are blocked while waiting and delivered only inside the wait, so
    // none is lost. `tick` is called about once a second while the case runs (progress redraw);
    // it may be empty.
    IsolatedCase run(size_t index, const volatile std::sig_atomic_t& stop_requested,
                     const std::function<void()>& tick);

    // Lets the worker tear its device down and exit; waits a bounded time. Returns what went
    // wrong in the teardown (the worker crashed, hung, exited non-zero), or nothing.
    std::optional<std::string> finish();

  private:
    void start();
    void ensure_running();  // starts a worker where none runs (none yet, or the last one ended)
    void retire();          // kills the worker's process group and forgets it

    const std::vector<std::pair<std::filesystem::path, model::Case>>& cases_;
    WorkerOptions options_;
    pid_t pid_ = -1;
    int socket_ = -1;     // the parent's end: commands out, frames in (non-blocking)
    std::string buffer_;  // bytes received and not yet parsed into frames
};

// run_case with every exception turned into verdict error, out-of-memory conditions
// (std::bad_alloc, VK_ERROR_OUT_OF_*_MEMORY) named as such; validation messages drained into
// the result. Used in workers and with --no-isolation.
CaseResult run_case_guarded(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                            const RunOptions& options);

// "SIGSEGV (Segmentation fault)".
std::string describe_signal(int signal_number);

}  // namespace asb::runner
