// Process isolation for `asbench run` and `asbench compare`: cases run in a forked worker process
// that creates its own Vulkan instance and device (one runner::DevicePool) and runs
// runner::run_case for one case after another. The parent first asks it which device it opened
// (the probe; the pool it creates for that serves the cases), then sends it the index of the next
// case over a socket; the worker answers with the case's size (so the timeout can scale) and then
// its CaseResult as results.json text. The parent loads no Vulkan driver. A worker killed by a
// signal makes its case crashed, one that outlives the case's timeout is killed with its whole
// process group and makes it timed_out, one that runs out of memory says so in the case's reason;
// each time a NEW worker is started for the cases that remain, and the run goes on.
//
// Why one persistent worker and not a fork per case: creating the instance and device (loading the
// driver) costs about 0.3 s per case, and the device, its pipeline cache, the SPIR-V modules, the
// pipelines shared by key and the BLASes shared by content hash live only as long as the process
// does. A crash, hang or out-of-memory still costs only the case that caused it, because the worker
// is replaced. The trade-off: a case that does NOT crash but leaves the driver in a bad state passes
// that state on to the cases after it in the same worker. Run a suspect case alone, or with
// `--no-isolation` under a debugger, to tell.
//
// Interleaved (`asbench compare`): the worker measures each timed metric in rounds, one submission
// a round, and after each sends a "round" frame with its samples and waits for "go" (another round)
// or "stop"; the parent alternates two workers, so only one of them works at any moment.
#pragma once

#include <sys/types.h>

#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "isolation/case_budget.hpp"
#include "runner/case_runner.hpp"

namespace asb::isolation {

struct WorkerOptions {
    bool validation = false;
    std::string device_selector;
    std::filesystem::path cache_dir, spirv_dir;
    runner::RunOptions run;
    TimeoutPolicy timeouts;
    std::function<void(const model::Case&)> before_case;  // test hooks (isolation/test_hooks.hpp)
    // Set in the worker before it loads a driver (VK_DRIVER_FILES, LP_NUM_THREADS, ...).
    std::vector<std::pair<std::string, std::string>> environment;
    // A cgroup folder the worker joins before it loads a driver (cgroup v1 cpu controller, to slow it).
    std::filesystem::path cgroup;
    // Interleaved rounds (see above); with rewarm_submissions untimed submissions before each round.
    bool interleaved = false;
    int rewarm_submissions = -1;  // -1: 1 on a GPU (its clocks fall while the other side works), 0 on a CPU
};

struct DeviceProbe {
    result::DeviceIdentity identity;
    bool is_cpu = false;
};

struct IsolatedCase {
    result::CaseResult result;
    bool interrupted = false;    // the run was interrupted while the case ran: it counts as not run
    double timeout_seconds = 0;  // the timeout that applied last
};

// One turn of an interleaved case: the worker measured a round of `metric` (and waits for go or
// stop), or the case ended.
struct Turn {
    bool round = false;
    std::string metric;
    std::vector<double> samples;
    double cpu_seconds = 0;
    IsolatedCase ended;  // when !round
};

// The persistent worker of a run over `cases` (which must outlive it). It is forked on the first
// probe() or run() (the parent has loaded no driver then, nor ever) and again after a case that
// cost it.
class CaseWorker {
  public:
    CaseWorker(const std::vector<std::pair<std::filesystem::path, model::Case>>& cases, const WorkerOptions& options);
    ~CaseWorker();  // a worker still running is killed with its process group
    CaseWorker(const CaseWorker&) = delete;
    CaseWorker& operator=(const CaseWorker&) = delete;

    // Opens the device in the worker (started if none runs) and reports which one it is; the
    // worker keeps it for the cases. Throws std::runtime_error with the worker's reason when no
    // device fits or the worker fails before it names one (the worker is then gone).
    DeviceProbe probe();

    // Runs cases[index] in the worker. `stop_requested` (set by a signal handler, non-zero: the
    // signal) is watched while the case runs: the worker is killed and the case recorded as not
    // run. Stop signals are blocked while waiting and delivered only inside the wait, so none is
    // lost. `tick` is called about once a second while the case runs (progress redraw); may be empty.
    IsolatedCase run(size_t index, const volatile std::sig_atomic_t& stop_requested, const std::function<void()>& tick);

    // Interleaved: start cases[index], then answer each round with next_turn(more).
    Turn start(size_t index, const volatile std::sig_atomic_t& stop_requested);
    Turn next_turn(bool more, const volatile std::sig_atomic_t& stop_requested);

    // Lets the worker tear its device down and exit; waits a bounded time. Returns what went
    // wrong in the teardown (the worker crashed, hung, exited non-zero), or nothing.
    std::optional<std::string> finish();

  private:
    void start();
    void ensure_running();  // starts a worker where none runs (none yet, or the last one ended)
    void retire();          // kills the worker's process group and forgets it
    Turn wait_turn(const volatile std::sig_atomic_t* stop_requested, const std::function<void()>& tick);

    const std::vector<std::pair<std::filesystem::path, model::Case>>& cases_;
    WorkerOptions options_;
    pid_t pid_ = -1;
    int socket_ = -1;     // the parent's end: commands out, frames in (non-blocking)
    std::string buffer_;  // bytes received and not yet parsed into frames
    size_t current_ = 0;  // the case in progress
    std::optional<CaseSize> current_size_;
    std::optional<uint64_t> oom_kills_before_;
};

// run_case with every exception turned into verdict error, out-of-memory conditions
// (std::bad_alloc, VK_ERROR_OUT_OF_*_MEMORY) named as such; validation messages drained into
// the result. Used in workers and with --no-isolation.
result::CaseResult run_case_guarded(const model::Case& c, const std::filesystem::path& case_path,
                                    runner::DevicePool& pool, const runner::RunOptions& options);

// "SIGSEGV (Segmentation fault)".
std::string describe_signal(int signal_number);

}  // namespace asb::isolation
