#include "isolation/isolation.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "report/report.hpp"
#include "scene/scene.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define ASBENCH_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ASBENCH_UNDER_ASAN 1
#endif
#endif

namespace asb::runner {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// ---- frames on the worker's pipe: "ASBF <kind> <bytes>\n<payload>" ----

struct Frame {
    std::string kind;     // "size", "device", "results", "error"
    std::string payload;  // text; "results" holds results.json
};

class FrameWriter {
  public:
    explicit FrameWriter(int fd) : fd_(fd) {}
    void send(std::string_view kind, std::string_view payload) const {
        std::string frame = "ASBF " + std::string(kind) + " " + std::to_string(payload.size()) + "\n";
        frame.append(payload);
        const char* p = frame.data();
        size_t left = frame.size();
        while (left > 0) {
            ssize_t n = ::write(fd_, p, left);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) throw std::runtime_error(std::string("worker pipe: ") + std::strerror(errno));
            p += n;
            left -= static_cast<size_t>(n);
        }
    }

  private:
    int fd_;
};

// Takes every complete frame off the front of `buffer`.
void parse_frames(std::string& buffer, std::vector<Frame>& frames) {
    for (;;) {
        size_t eol = buffer.find('\n');
        if (eol == std::string::npos) return;
        std::istringstream header(buffer.substr(0, eol));
        std::string magic, kind;
        size_t bytes = 0;
        if (!(header >> magic >> kind >> bytes) || magic != "ASBF") {
            // Not ours: drop the line so a stray write cannot wedge the parser.
            buffer.erase(0, eol + 1);
            continue;
        }
        if (buffer.size() < eol + 1 + bytes) return;
        frames.push_back({kind, buffer.substr(eol + 1, bytes)});
        buffer.erase(0, eol + 1 + bytes);
    }
}

const Frame* find_frame(const std::vector<Frame>& frames, std::string_view kind) {
    for (const auto& f : frames)
        if (f.kind == kind) return &f;
    return nullptr;
}

std::string size_text(const CaseSize& s) {
    return "primitive_builds " + std::to_string(s.primitive_builds) + "\nray_traces " +
           std::to_string(s.ray_traces) + "\ntimed_metrics " + std::to_string(s.timed_metrics) +
           "\npipelines " + std::to_string(s.pipelines) + "\n";
}

std::optional<CaseSize> size_from_text(const std::string& text) {
    std::istringstream in(text);
    CaseSize s;
    std::string key;
    uint64_t value = 0;
    int seen = 0;
    while (in >> key >> value) {
        if (key == "primitive_builds") s.primitive_builds = value, ++seen;
        if (key == "ray_traces") s.ray_traces = value, ++seen;
        if (key == "timed_metrics") s.timed_metrics = static_cast<uint32_t>(value), ++seen;
        if (key == "pipelines") s.pipelines = static_cast<uint32_t>(value), ++seen;
    }
    if (seen != 4) return std::nullopt;
    return s;
}

// ---- the worker process ----

// The kernel's count of OOM kills in this process's cgroup (v2), when readable.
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

// SIGINT and SIGTERM blocked for the lifetime of the object; `waiting_mask()` is the mask to wait
// under (the old one with both unblocked), so that a signal can only arrive inside ppoll.
class InterruptWindow {
  public:
    InterruptWindow() {
        sigset_t block;
        sigemptyset(&block);
        sigaddset(&block, SIGINT);
        sigaddset(&block, SIGTERM);
        sigprocmask(SIG_BLOCK, &block, &old_);
        waiting_ = old_;
        sigdelset(&waiting_, SIGINT);
        sigdelset(&waiting_, SIGTERM);
    }
    ~InterruptWindow() { sigprocmask(SIG_SETMASK, &old_, nullptr); }
    InterruptWindow(const InterruptWindow&) = delete;
    InterruptWindow& operator=(const InterruptWindow&) = delete;
    const sigset_t* waiting_mask() const { return &waiting_; }

  private:
    sigset_t old_{}, waiting_{};
};

// Forks a worker that runs `body` (given its end of a socket pair) and exits with its return
// value; never returns in the child. `parent_end` gets the parent's end, non-blocking.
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
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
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

// Blocking, in the worker: the next frame from the parent, or nothing once the parent has closed
// its end.
std::optional<Frame> receive_frame(int fd, std::string& buffer) {
    std::vector<Frame> frames;
    for (;;) {
        parse_frames(buffer, frames);
        if (!frames.empty()) {
            // The parent sends one command and waits for its answer: never two at once.
            if (frames.size() > 1) throw std::runtime_error("worker: two commands at once");
            return frames.front();
        }
        char chunk[4096];
        ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n > 0) buffer.append(chunk, static_cast<size_t>(n));
        if (n == 0) return std::nullopt;
        if (n < 0 && errno != EINTR)
            throw std::runtime_error(std::string("worker socket: ") + std::strerror(errno));
    }
}

// In the parent: false when the worker's end is gone.
bool send_frame(int fd, std::string_view kind, std::string_view payload) {
    std::string frame = "ASBF " + std::string(kind) + " " + std::to_string(payload.size()) + "\n";
    frame.append(payload);
    size_t sent = 0;
    while (sent < frame.size()) {
        ssize_t n = ::send(fd, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
        if (n > 0) {
            sent += static_cast<size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            pollfd pfd{fd, POLLOUT, 0};
            ::poll(&pfd, 1, 100);
            continue;
        }
        return false;
    }
    return true;
}

struct WorkerEnd {
    std::vector<Frame> frames;
    bool reaped = false;
    int status = 0;  // waitpid status when reaped
    bool timed_out = false;
    int interrupted_by = 0;  // the signal that stopped the run
    double seconds = 0;
    double timeout_seconds = 0;
};

bool drain(int fd, std::string& buffer) {  // false at end of file
    char chunk[65536];
    for (;;) {
        ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n > 0) {
            buffer.append(chunk, static_cast<size_t>(n));
            continue;
        }
        if (n == 0) return false;
        if (errno == EINTR) continue;
        return true;  // EAGAIN: nothing more for now
    }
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

// Reads frames until the worker exits, its timeout passes, the run is interrupted or (with
// `until_results`) a "results" frame has arrived; the worker is then left running. `open`: the
// socket has not reached end of file; `buffer` keeps what is not yet a whole frame.
WorkerEnd wait_for_worker(pid_t pid, int fd, bool& open, std::string& buffer, const InterruptWindow& window,
                          const std::function<double(const std::vector<Frame>&)>& timeout_for,
                          const volatile std::sig_atomic_t* stop_requested, const std::function<void()>& tick,
                          bool until_results) {
    WorkerEnd end;
    const auto start = Clock::now();
    auto last_tick = start;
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
        if (until_results && find_frame(end.frames, "results")) break;
        if (stop_requested && *stop_requested) {
            end.interrupted_by = *stop_requested;
            kill_group_and_reap(pid, end);
            break;
        }
        double elapsed = seconds_since(start);
        if (elapsed >= end.timeout_seconds) {
            end.timed_out = true;
            kill_group_and_reap(pid, end);
            break;
        }
        if (tick && seconds_since(last_tick) >= 1.0) {
            tick();
            last_tick = Clock::now();
        }
        double wait = std::min(end.timeout_seconds - elapsed, open ? 1.0 : 0.02);
        timespec ts{};
        ts.tv_sec = static_cast<time_t>(wait);
        ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
        pollfd pfd{fd, POLLIN, 0};
        ::ppoll(open ? &pfd : nullptr, open ? 1 : 0, &ts, window.waiting_mask());
    }
    end.seconds = seconds_since(start);
    return end;
}

CaseResult shell_result(const model::Case& c, const std::filesystem::path& case_path) {
    CaseResult r;
    r.name = c.name;
    r.file = case_path.string();
    r.tier = std::string(model::to_string(c.tier));
    r.tags = c.tags;
    return r;
}

bool is_out_of_memory(VkResult result) {
    return result == VK_ERROR_OUT_OF_HOST_MEMORY || result == VK_ERROR_OUT_OF_DEVICE_MEMORY ||
           result == VK_ERROR_OUT_OF_POOL_MEMORY;
}

template <class Body>
CaseResult guarded(const model::Case& c, const std::filesystem::path& case_path, DevicePool* pool,
                   Body&& body) {
    const auto start = Clock::now();
    CaseResult r;
    try {
        return body();
    } catch (const std::bad_alloc& e) {
        r = shell_result(c, case_path);
        r.reason = std::string("out of memory: a host allocation failed (") + e.what() + ")";
    } catch (const vk::VulkanError& e) {
        r = shell_result(c, case_path);
        r.reason = (is_out_of_memory(e.result()) ? "out of memory: " : "") + std::string(e.what());
    } catch (const std::exception& e) {
        r = shell_result(c, case_path);
        r.reason = e.what();
    }
    r.verdict = Verdict::error;
    r.wall_seconds = seconds_since(start);
    if (pool) {
        r.validation_messages = pool->instance().validation_messages().drain();
        if (!r.validation_messages.empty())
            r.reason += "; " + std::to_string(r.validation_messages.size()) +
                        " validation message(s): " + r.validation_messages.front();
    }
    return r;
}

// Test hook: allocate under an address-space limit 256 MiB above what is mapped now, until
// the allocator fails. The limit is restored on the way out.
void exhaust_memory() {
    rlimit old{};
    ::getrlimit(RLIMIT_AS, &old);
    struct Restore {
        rlimit limit;
        ~Restore() { ::setrlimit(RLIMIT_AS, &limit); }
    } restore{old};
    uint64_t mapped_kib = 0;
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "VmSize:") {
            status >> mapped_kib;
            break;
        }
        status.ignore(4096, '\n');
    }
    rlimit lowered = old;
    lowered.rlim_cur = static_cast<rlim_t>((mapped_kib + 256 * 1024) * 1024);
    if (old.rlim_cur != RLIM_INFINITY && old.rlim_cur < lowered.rlim_cur) lowered.rlim_cur = old.rlim_cur;
    if (::setrlimit(RLIMIT_AS, &lowered) != 0)
        throw std::runtime_error(std::string("test hook: cannot lower RLIMIT_AS: ") + std::strerror(errno));
    std::vector<std::unique_ptr<char[]>> chunks;
    for (int i = 0; i < 4096; ++i) {  // 64 GiB of address space at most
        // nothrow + throw: the same as operator new, and also under ASan's allocator_may_return_null.
        char* chunk = new (std::nothrow) char[16u << 20];
        if (!chunk) throw std::bad_alloc();
        chunks.emplace_back(chunk);
    }
    throw std::runtime_error("test hook: the address-space limit did not stop the allocations");
}

std::string describe_status(int status) {
    if (WIFSIGNALED(status))
        return "killed by " + describe_signal(WTERMSIG(status)) +
               (WTERMSIG(status) == SIGABRT
                    ? ": an assertion, std::terminate or a sanitizer report (see stderr)"
                    : "");
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    return "ended with wait status " + std::to_string(status);
}

std::string format_seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", s);
    return buf;
}

}  // namespace

std::string describe_signal(int signal_number) {
    const char* abbrev = ::sigabbrev_np(signal_number);
    const char* what = ::sigdescr_np(signal_number);
    std::string s = abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal_number);
    if (what) s += std::string(" (") + what + ")";
    return s;
}

DeviceIdentity identity_of(const vk::Capabilities& caps) {
    DeviceIdentity id;
    id.name = caps.device_name;
    id.driver_name = caps.driver_name;
    id.driver_info = caps.driver_info;
    id.driver_version = caps.driver_version;
    id.vendor_id = caps.vendor_id;
    id.device_id = caps.device_id;
    id.api_version = caps.api_version;
    id.driver_uuid = hex_string(caps.driver_uuid, VK_UUID_SIZE);
    id.baseline_key = baseline_key(caps);
    return id;
}

CaseSize case_size(const model::Case& c, const scene::Scene& s) {
    CaseSize size;
    uint64_t states = 1 + s.tlas.frames.size();
    uint64_t blas_updates = 0;
    for (const auto& b : s.blases) {
        uint64_t primitives = 0;
        for (const auto& g : b.built.geometries) primitives += g.primitive_count;
        // The first build, then per update step the update and a full rebuild to compare with;
        // compaction and serialization copy the structure once each.
        size.primitive_builds +=
            primitives * (1 + 2 * b.updates.size() + (b.compact ? 1 : 0) + (b.serialize ? 2 : 0));
        blas_updates += b.updates.size();
    }
    states += blas_updates;
    size.primitive_builds += s.tlas.instances.size() * (1 + s.tlas.frames.size() + blas_updates);
    std::set<uint32_t> pipeline_flags;
    for (const auto& batch : s.batches) {
        size.ray_traces += batch.rays.size() * states;
        pipeline_flags.insert(batch.pipeline_flags);
    }
    size.pipelines = static_cast<uint32_t>(pipeline_flags.size());
    for (auto metric : c.check.timed) {
        if (metric == model::Metric::blas_build) size.timed_metrics += static_cast<uint32_t>(s.blases.size());
        if (metric == model::Metric::tlas_build) size.timed_metrics += 1;
        if (metric == model::Metric::trace || metric == model::Metric::reference)
            size.timed_metrics += static_cast<uint32_t>(s.batches.size());
    }
    return size;
}

double case_timeout_seconds(const TimeoutPolicy& p, const std::optional<CaseSize>& size) {
    if (p.fixed_seconds) return *p.fixed_seconds;
    double t = p.base_seconds;
    if (size) {
        t += size->timed_metrics * (p.time_budget_seconds + p.seconds_per_timed_metric);
        t += static_cast<double>(size->primitive_builds) * p.seconds_per_primitive_build;
        t += static_cast<double>(size->ray_traces) * p.seconds_per_ray_trace;
        t += size->pipelines * p.seconds_per_pipeline;
    }
    double slowdown = p.slowdown;
#ifdef ASBENCH_UNDER_ASAN
    slowdown *= 3;  // the harness itself runs instrumented
#endif
    return t * slowdown;
}

TestHooks TestHooks::from_environment() {
    auto get = [](const char* name) {
        const char* v = std::getenv(name);
        return std::string(v ? v : "");
    };
    return {get("ASBENCH_TEST_CRASH_CASE"), get("ASBENCH_TEST_HANG_CASE"), get("ASBENCH_TEST_OOM_CASE")};
}

CaseResult run_case_guarded(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                            const RunOptions& options) {
    return guarded(c, case_path, &pool, [&] { return run_case(c, case_path, pool, options); });
}

CaseWorker::CaseWorker(const std::vector<std::pair<std::filesystem::path, model::Case>>& cases,
                       const WorkerOptions& options)
    : cases_(cases), options_(options) {}

CaseWorker::~CaseWorker() {
    retire();
}

void CaseWorker::retire() {
    if (pid_ > 0) {
        WorkerEnd end;
        kill_group_and_reap(pid_, end);
    }
    if (socket_ >= 0) ::close(socket_);
    pid_ = -1;
    socket_ = -1;
    buffer_.clear();
}

void CaseWorker::start() {
    buffer_.clear();
    pid_ = start_worker(socket_, [this](int worker_end) {
        const FrameWriter out(worker_end);
        const WorkerOptions& options = options_;
        std::unique_ptr<DevicePool> pool;  // opened by the probe or the first case, kept for every later one
        auto open_pool = [&] {
            pool = std::make_unique<DevicePool>(options.validation, options.device_selector,
                                                options.cache_dir, options.spirv_dir);
        };
        std::string commands;
        while (auto command = receive_frame(worker_end, commands)) {
            if (command->kind == "probe") {
                try {
                    if (!pool) open_pool();
                } catch (const std::exception& e) {
                    out.send("error", e.what());
                    return 3;
                }
                RunResult identity;
                identity.device = identity_of(pool->physical().caps);
                out.send("device", pool->physical().caps.is_cpu ? "is_cpu 1\n" : "is_cpu 0\n");
                out.send("results", report::results_to_json(identity));
                continue;
            }
            if (command->kind != "case") throw std::runtime_error("worker: unknown command " + command->kind);
            const size_t index = std::stoul(command->payload);
            if (index >= cases_.size()) throw std::runtime_error("worker: no case " + command->payload);
            const auto& [case_path, c] = cases_[index];
            if (c.name == options.hooks.crash_case) {
                std::signal(SIGSEGV, SIG_DFL);  // a plain crash, also under ASan (which catches SIGSEGV)
                std::raise(SIGSEGV);
            }
            if (c.name == options.hooks.hang_case)
                for (;;) ::pause();
            CaseResult result;
            if (!pool)
                result = guarded(c, case_path, nullptr, [&] {
                    open_pool();
                    return CaseResult{};
                });
            if (pool)
                result = guarded(c, case_path, pool.get(), [&] {
                    if (c.name == options.hooks.oom_case) exhaust_memory();
                    // The size as soon as the scene is built, so the parent can scale the timeout.
                    return run_case(c, case_path, *pool, options.run, [&](const scene::Scene& s) {
                        out.send("size", size_text(case_size(c, s)));
                    });
                });
            RunResult one;
            one.device = pool ? identity_of(pool->physical().caps) : DeviceIdentity{};
            one.cases.push_back(std::move(result));
            out.send("results", report::results_to_json(one));
        }
        pool.reset();  // the parent has closed its end: every result is safe with it
        return 0;
    });
}

void CaseWorker::ensure_running() {
    if (pid_ > 0) {  // a worker that died between commands is not the next command's fault
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) pid_ = -1;
        if (pid_ < 0) retire();
    }
    if (pid_ < 0) start();
}

DeviceProbe CaseWorker::probe() {
    InterruptWindow window;
    ensure_running();
    send_frame(socket_, "probe", "");
    bool open = true;
    auto end = wait_for_worker(
        pid_, socket_, open, buffer_, window,
        [&](const std::vector<Frame>&) { return case_timeout_seconds(options_.timeouts, std::nullopt); },
        nullptr, {}, true);
    const Frame* error = find_frame(end.frames, "error");
    const Frame* device = find_frame(end.frames, "device");
    const Frame* results = find_frame(end.frames, "results");
    if (end.reaped || end.timed_out) {
        pid_ = -1;  // reaped, or killed (and reaped where it could be)
        retire();
    }
    if (error) throw std::runtime_error(error->payload);
    if (!device || !results) {
        std::string how = end.timed_out ? "timed out after " + format_seconds(end.seconds) + " s"
                          : end.reaped  ? describe_status(end.status)
                                        : "could not be reaped";
        throw std::runtime_error("the worker " + how + " before it named a device");
    }
    DeviceProbe probe;
    probe.identity = report::results_from_json(results->payload, "device probe of the worker").device;
    probe.is_cpu = device->payload.find("is_cpu 1") != std::string::npos;
    return probe;
}

IsolatedCase CaseWorker::run(size_t index, const volatile std::sig_atomic_t& stop_requested,
                             const std::function<void()>& tick) {
    const auto& [case_path, c] = cases_.at(index);
    const auto oom_kills_before = cgroup_oom_kills();
    InterruptWindow window;
    ensure_running();
    // A worker gone before it read the command shows up below, as a worker that ended.
    send_frame(socket_, "case", std::to_string(index));
    bool open = true;
    auto end = wait_for_worker(
        pid_, socket_, open, buffer_, window,
        [&](const std::vector<Frame>& frames) {
            std::optional<CaseSize> size;
            if (const Frame* f = find_frame(frames, "size")) size = size_from_text(f->payload);
            return case_timeout_seconds(options_.timeouts, size);
        },
        &stop_requested, tick, true);
    if (end.reaped || end.timed_out || end.interrupted_by) {
        pid_ = -1;  // reaped, or killed (and reaped where it could be)
        retire();
    }

    IsolatedCase out;
    out.timeout_seconds = end.timeout_seconds;
    const Frame* results = find_frame(end.frames, "results");
    const Frame* size_frame = find_frame(end.frames, "size");
    bool have_result = false;
    if (results) {
        try {
            auto run = report::results_from_json(results->payload, "worker of " + c.name);
            if (run.cases.size() != 1)
                throw std::runtime_error("it holds " + std::to_string(run.cases.size()) + " cases, not one");
            out.result = std::move(run.cases.front());
            have_result = true;
        } catch (const std::exception& e) {
            retire();  // what else it says cannot be trusted either
            out.result = shell_result(c, case_path);
            out.result.verdict = Verdict::error;
            out.result.reason = std::string("the worker sent an unreadable result: ") + e.what();
            out.result.wall_seconds = end.seconds;
            return out;
        }
    }
    if (have_result && !end.reaped) {
        // Out of memory inside the worker: the case is recorded as it said, and a fresh worker
        // takes the next case rather than one whose heaps are in an unknown state.
        if (out.result.reason.rfind("out of memory", 0) == 0) retire();
        return out;
    }

    if (end.interrupted_by && !have_result) {
        out.interrupted = true;
        out.result = shell_result(c, case_path);
        out.result.verdict = Verdict::skipped;
        out.result.reason = "not run: the run was interrupted by " + describe_signal(end.interrupted_by) +
                            " while this case ran; its worker was killed";
        out.result.wall_seconds = end.seconds;
        return out;
    }

    std::string what;
    Verdict verdict = Verdict::crashed;
    if (end.timed_out) {
        verdict = Verdict::timed_out;
        what = "timed out: the worker ran " + format_seconds(end.seconds) + " s, past its limit of " +
               format_seconds(end.timeout_seconds) + " s " +
               (options_.timeouts.fixed_seconds ? std::string("(--case-timeout)")
                : size_frame                    ? "(scaled to the case's size)"
                                                : "(before the case's size was known)") +
               "; its process group was killed with SIGKILL";
    } else if (!end.reaped) {
        what = "the worker could not be reaped";
    } else {
        what = "the worker was " + describe_status(end.status);
        if (WIFSIGNALED(end.status) && WTERMSIG(end.status) == SIGKILL) {
            auto oom_kills_after = cgroup_oom_kills();
            if (oom_kills_before && oom_kills_after && *oom_kills_after > *oom_kills_before)
                what = "out of memory: the kernel's OOM killer killed the worker (SIGKILL)";
            else
                what += ", not sent by asbench (the kernel's OOM killer is the usual sender)";
        }
        if (WIFEXITED(end.status)) {
            verdict = WEXITSTATUS(end.status) == 0 && !have_result ? Verdict::error : Verdict::crashed;
            what += have_result ? "" : " without sending a result";
        }
    }
    if (have_result) {
        // The case finished and sent its result; the worker ended right afterwards.
        const bool clean_exit = WIFEXITED(end.status) && WEXITSTATUS(end.status) == 0;
        if (clean_exit) return out;
        out.result.reason = what + ", after the case had finished; the case itself: " +
                            std::string(to_string(out.result.verdict)) +
                            (out.result.reason.empty() ? "" : ": " + out.result.reason);
        out.result.verdict = verdict;
        return out;
    }
    out.result = shell_result(c, case_path);
    out.result.verdict = verdict;
    out.result.reason = what;
    out.result.wall_seconds = end.seconds;
    return out;
}

std::optional<std::string> CaseWorker::finish() {
    if (pid_ < 0) return std::nullopt;
    InterruptWindow window;
    ::shutdown(socket_, SHUT_WR);  // end of file for the worker: it tears its device down and exits
    bool open = true;
    auto end = wait_for_worker(
        pid_, socket_, open, buffer_, window,
        [&](const std::vector<Frame>&) { return case_timeout_seconds(options_.timeouts, std::nullopt); },
        nullptr, {}, false);
    pid_ = -1;
    retire();
    std::string what;
    if (end.timed_out)
        what = "timed out after " + format_seconds(end.seconds) + " s and was killed";
    else if (!end.reaped)
        what = "could not be reaped";
    else if (!WIFEXITED(end.status) || WEXITSTATUS(end.status) != 0)
        what = "was " + describe_status(end.status);
    if (what.empty()) return std::nullopt;
    return "the worker " + what + " while tearing its device down after its last case";
}

}  // namespace asb::runner
