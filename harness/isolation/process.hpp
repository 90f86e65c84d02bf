// Worker processes: fork with a socket, wait for frames with a timeout and the run's stop signal,
// kill a process group. Private to harness/isolation.
#pragma once

#include <sys/types.h>

#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "isolation/frames.hpp"

namespace asb::isolation {

// SIGINT, SIGTERM and SIGHUP blocked for the lifetime of the object; waiting_mask() is the mask to
// wait under (the old one with them unblocked), so that such a signal can only arrive inside ppoll.
class InterruptWindow {
  public:
    InterruptWindow();
    ~InterruptWindow();
    InterruptWindow(const InterruptWindow&) = delete;
    InterruptWindow& operator=(const InterruptWindow&) = delete;
    const sigset_t* waiting_mask() const { return &waiting_; }

  private:
    sigset_t old_{}, waiting_{};
};

// Forks a worker that runs `body` (given its end of a socket pair) and exits with its return
// value; never returns in the child. `parent_end` gets the parent's end, non-blocking. The child is
// its own process group and dies with the parent.
pid_t start_worker(int& parent_end, const std::function<int(int worker_end)>& body);

struct WorkerEnd {
    std::vector<Frame> frames;
    bool reaped = false;
    int status = 0;  // waitpid status when reaped
    bool timed_out = false;
    int interrupted_by = 0;  // the signal that stopped the run
    double seconds = 0;
    double timeout_seconds = 0;
};

// Reads frames until the worker exits, its timeout passes, the run is interrupted or a frame of one
// of `until_kinds` has arrived (empty: until it exits); the worker is then left running. `open`: the
// socket has not reached end of file; `buffer` keeps what is not yet a whole frame.
WorkerEnd wait_for_worker(pid_t pid, int fd, bool& open, std::string& buffer, const InterruptWindow& window,
                          const std::function<double(const std::vector<Frame>&)>& timeout_for,
                          const volatile std::sig_atomic_t* stop_requested, const std::function<void()>& tick,
                          const std::vector<std::string>& until_kinds);

void kill_group_and_reap(pid_t pid, WorkerEnd& end);

// The kernel's count of OOM kills in this process's cgroup (v2), when readable.
std::optional<uint64_t> cgroup_oom_kills();

std::string describe_status(int status);
std::string format_seconds(double s);

}  // namespace asb::isolation
