#include "isolation/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "isolation/case_worker.hpp"

namespace asb::isolation {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr int stop_signals[] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

InterruptWindow::InterruptWindow() {
    sigset_t block;
    sigemptyset(&block);
    for (int s : stop_signals) sigaddset(&block, s);
    sigprocmask(SIG_BLOCK, &block, &old_);
    waiting_ = old_;
    for (int s : stop_signals) sigdelset(&waiting_, s);
}

InterruptWindow::~InterruptWindow() {
    sigprocmask(SIG_SETMASK, &old_, nullptr);
}

std::optional<uint64_t> cgroup_oom_kills() {
    std::ifstream cgroup("/proc/self/cgroup");
    std::string line, path;
    while (std::getline(cgroup, line))
        if (line.rfind("0::", 0) == 0) path = line.substr(3);
    if (path.empty()) return std::nullopt;
    std::ifstream events("/sys/fs/cgroup" + path + "/memory.events");
    std::string key;
    uint64_t value = 0;
    while (events >> key >> value)
        if (key == "oom_kill") return value;
    return std::nullopt;
}

pid_t start_worker(int& parent_end, const std::function<int(int worker_end)>& body) {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0)
        throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
    std::fflush(nullptr);  // nothing buffered may be written twice
    const pid_t parent = ::getpid();
    pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
        ::close(fds[0]);
        ::setpgid(0, 0);  // its own process group: a timeout kills everything it started
        // Out of the terminal's process group, ^C reaches only the parent, which kills the worker;
        // if the parent dies without doing so, the worker goes too.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(70);
        for (int s : stop_signals) std::signal(s, SIG_DFL);
        std::signal(SIGPIPE, SIG_DFL);
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, nullptr);
        int rc = 70;
        try {
            rc = body(fds[1]);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench worker: %s\n", e.what());
        } catch (...) {
            std::fprintf(stderr, "asbench worker: unknown exception\n");
        }
        ::close(fds[1]);
        std::fflush(nullptr);
        ::_exit(rc);
    }
    ::setpgid(pid, pid);  // also here, so the group exists before the parent may kill it
    ::close(fds[1]);
    ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);
    parent_end = fds[0];
    return pid;
}

void kill_group_and_reap(pid_t pid, WorkerEnd& end) {
    ::kill(-pid, SIGKILL);
    ::kill(pid, SIGKILL);
    // A process stuck in the kernel (a GPU driver) may not die at once; wait a bounded time.
    auto start = Clock::now();
    while (seconds_since(start) < 10) {
        pid_t got = ::waitpid(pid, &end.status, WNOHANG);
        if (got == pid) {
            end.reaped = true;
            return;
        }
        ::usleep(2000);
    }
}

WorkerEnd wait_for_worker(pid_t pid, int fd, bool& open, std::string& buffer, const InterruptWindow& window,
                          const std::function<double(const std::vector<Frame>&)>& timeout_for,
                          const volatile std::sig_atomic_t* stop_requested, const std::function<void()>& tick,
                          const std::vector<std::string>& until_kinds) {
    WorkerEnd end;
    const auto start = Clock::now();
    auto last_tick = start;
    auto arrived = [&] {
        return std::any_of(until_kinds.begin(), until_kinds.end(),
                           [&](const std::string& kind) { return find_frame(end.frames, kind) != nullptr; });
    };
    for (;;) {
        if (open) open = drain(fd, buffer);
        // Reaped even while the socket stays open (something the worker started may hold it).
        if (::waitpid(pid, &end.status, WNOHANG) == pid) {
            end.reaped = true;
            if (open) open = drain(fd, buffer);  // what it wrote before it exited is in the socket
            parse_frames(buffer, end.frames);
            end.timeout_seconds = timeout_for(end.frames);
            break;
        }
        parse_frames(buffer, end.frames);
        end.timeout_seconds = timeout_for(end.frames);
        if (arrived()) break;
        if (stop_requested && *stop_requested) {
            end.interrupted_by = *stop_requested;
            kill_group_and_reap(pid, end);
            break;
        }
        const double elapsed = seconds_since(start);
        if (elapsed >= end.timeout_seconds) {
            end.timed_out = true;
            kill_group_and_reap(pid, end);
            break;
        }
        if (tick && seconds_since(last_tick) >= 1.0) {
            tick();
            last_tick = Clock::now();
        }
        const double wait = std::min(end.timeout_seconds - elapsed, open ? 1.0 : 0.02);
        timespec ts{};
        ts.tv_sec = static_cast<time_t>(wait);
        ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
        pollfd pfd{fd, POLLIN, 0};
        ::ppoll(open ? &pfd : nullptr, open ? 1 : 0, &ts, window.waiting_mask());
    }
    end.seconds = seconds_since(start);
    return end;
}

std::string describe_status(int status) {
    if (WIFSIGNALED(status))
        return "killed by " + describe_signal(WTERMSIG(status)) +
               (WTERMSIG(status) == SIGABRT ? ": an assertion, std::terminate or a sanitizer report (see stderr)" : "");
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    return "ended with wait status " + std::to_string(status);
}

std::string format_seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", s);
    return buf;
}

}  // namespace asb::isolation
