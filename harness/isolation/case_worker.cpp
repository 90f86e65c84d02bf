#include "isolation/case_worker.hpp"

#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <sstream>

#include "isolation/frames.hpp"
#include "isolation/process.hpp"
#include "measure/repeat.hpp"
#include "report/report.hpp"
#include "runner/device_pool.hpp"
#include "scene/scene.hpp"

namespace asb::isolation {
namespace {

using Clock = std::chrono::steady_clock;
using result::CaseResult;
using result::Verdict;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

bool is_out_of_memory(VkResult result) {
    return result == VK_ERROR_OUT_OF_HOST_MEMORY || result == VK_ERROR_OUT_OF_DEVICE_MEMORY ||
           result == VK_ERROR_OUT_OF_POOL_MEMORY;
}

template <class Body>
CaseResult guarded(const model::Case& c, const std::filesystem::path& case_path, runner::DevicePool* pool, Body&& body) {
    const auto start = Clock::now();
    CaseResult r;
    try {
        return body();
    } catch (const std::bad_alloc& e) {
        r = runner::shell_result(c, case_path);
        r.reason = std::string("out of memory: a host allocation failed (") + e.what() + ")";
    } catch (const vk::VulkanError& e) {
        r = runner::shell_result(c, case_path);
        r.reason = (is_out_of_memory(e.result()) ? "out of memory: " : "") + std::string(e.what());
    } catch (const std::exception& e) {
        r = runner::shell_result(c, case_path);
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

// Before the worker loads a driver: its environment and cgroup (A/B sides differ in these).
void prepare_worker_process(const WorkerOptions& options) {
    for (const auto& [name, value] : options.environment) ::setenv(name.c_str(), value.c_str(), 1);
    if (!options.cgroup.empty()) {
        std::ofstream procs(options.cgroup / "cgroup.procs");
        procs << ::getpid() << "\n";
        procs.flush();
        if (!procs) throw std::runtime_error("cannot join the cgroup " + options.cgroup.string() + " (cgroup.procs)");
    }
}

std::string round_payload(const std::string& metric, const measure::Submission& submission) {
    std::string payload = metric + "\n";
    char number[40];
    std::snprintf(number, sizeof number, "%.17g\n", submission.cpu_wall_seconds);
    payload += number;
    for (double seconds : submission.device_seconds) {
        std::snprintf(number, sizeof number, "%.17g ", seconds);
        payload += number;
    }
    return payload + "\n";
}

// The interleaved measurer of a worker: warm up alone (while the other side waits), then one
// submission a round, each sent to the parent, until it says stop.
runner::MetricMeasurer interleaved_measurer(const FrameWriter& out, int fd, std::string& buffer,
                                            const WorkerOptions& options,
                                            const std::unique_ptr<runner::DevicePool>& pool) {
    return [&out, fd, &buffer, &options, &pool](const std::string& metric, const measure::Submit& submit,
                                                const measure::PlainLoop&) {
        const measure::RepeatOptions repeat =
            runner::repeat_options(options.run, pool && pool->physical().caps.is_cpu);
        measure::TimingMethod method = measure::warm_up(submit, repeat);
        method.kind = "interleaved";
        const int rewarm = options.rewarm_submissions >= 0 ? options.rewarm_submissions
                                                           : (pool && pool->physical().caps.is_cpu ? 0 : 1);
        std::vector<double> samples;
        double time_spent = method.warmup_seconds;
        for (;;) {
            for (int i = 0; i < rewarm; ++i) submit(method.repetitions_per_submission);
            const measure::Submission submission = submit(method.repetitions_per_submission);
            samples.insert(samples.end(), submission.device_seconds.begin(), submission.device_seconds.end());
            time_spent += submission.cpu_wall_seconds;
            ++method.submissions;
            out.send("round", round_payload(metric, submission));
            const auto reply = receive_frame(fd, buffer);
            if (!reply) throw std::runtime_error("worker: the parent went away during a round");
            if (reply->kind == "stop") break;
            if (reply->kind != "go") throw std::runtime_error("worker: expected go or stop, got " + reply->kind);
        }
        measure::TimingStats stats = measure::summarize(std::move(samples));
        stats.method = method;
        stats.time_spent = time_spent;
        return stats;
    };
}

int worker_body(int fd, const std::vector<std::pair<std::filesystem::path, model::Case>>& cases,
                const WorkerOptions& options) {
    const FrameWriter out(fd);
    prepare_worker_process(options);
    std::unique_ptr<runner::DevicePool> pool;  // opened by the probe or the first case, kept for every later one
    auto open_pool = [&] {
        pool = std::make_unique<runner::DevicePool>(options.validation, options.device_selector, options.cache_dir,
                                                    options.spirv_dir);
    };
    std::string commands;
    runner::RunOptions run = options.run;
    if (options.interleaved) run.measure = interleaved_measurer(out, fd, commands, options, pool);
    while (auto command = receive_frame(fd, commands)) {
        if (command->kind == "probe") {
            try {
                if (!pool) open_pool();
            } catch (const std::exception& e) {
                out.send("error", e.what());
                return 3;
            }
            result::RunResult identity;
            identity.device = runner::identity_of(pool->physical().caps);
            out.send("device", pool->physical().caps.is_cpu ? "is_cpu 1\n" : "is_cpu 0\n");
            out.send("results", report::results_to_json(identity));
            continue;
        }
        if (command->kind != "case") throw std::runtime_error("worker: unknown command " + command->kind);
        const size_t index = std::stoul(command->payload);
        if (index >= cases.size()) throw std::runtime_error("worker: no case " + command->payload);
        const auto& [case_path, c] = cases[index];
        CaseResult result;
        if (!pool)
            result = guarded(c, case_path, nullptr, [&] {
                open_pool();
                return CaseResult{};
            });
        if (pool)
            result = guarded(c, case_path, pool.get(), [&] {
                if (options.before_case) options.before_case(c);
                // The size as soon as the scene is built, so the parent can scale the timeout.
                return runner::run_case(c, case_path, *pool, run,
                                        [&](const scene::Scene& s) { out.send("size", size_text(case_size(c, s))); });
            });
        result::RunResult one;
        one.device = pool ? runner::identity_of(pool->physical().caps) : result::DeviceIdentity{};
        one.cases.push_back(std::move(result));
        out.send("results", report::results_to_json(one));
    }
    pool.reset();  // the parent has closed its end: every result is safe with it
    return 0;
}

bool parse_round(const std::string& payload, Turn& turn) {
    std::istringstream in(payload);
    if (!std::getline(in, turn.metric)) return false;
    std::string line;
    if (!std::getline(in, line)) return false;
    turn.cpu_seconds = std::strtod(line.c_str(), nullptr);
    double seconds = 0;
    while (in >> seconds) turn.samples.push_back(seconds);
    return !turn.samples.empty();
}

// What a worker that ended (or was killed) during a case leaves: the case's result with the
// verdict the ending gives it.
IsolatedCase case_after_end(const model::Case& c, const std::filesystem::path& case_path, const WorkerEnd& end,
                            const TimeoutPolicy& timeouts, bool size_known, std::optional<uint64_t> oom_kills_before,
                            bool had_result) {
    IsolatedCase out;
    out.timeout_seconds = end.timeout_seconds;
    if (end.interrupted_by) {
        out.interrupted = true;
        out.result = runner::shell_result(c, case_path);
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
               (timeouts.fixed_seconds ? std::string("(--case-timeout)")
                : size_known          ? "(scaled to the case's size)"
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
            verdict = WEXITSTATUS(end.status) == 0 && !had_result ? Verdict::error : Verdict::crashed;
            what += had_result ? "" : " without sending a result";
        }
    }
    out.result = runner::shell_result(c, case_path);
    out.result.verdict = verdict;
    out.result.reason = what;
    out.result.wall_seconds = end.seconds;
    return out;
}

}  // namespace

Turn CaseWorker::wait_turn(const volatile std::sig_atomic_t* stop_requested, const std::function<void()>& tick) {
    const auto& [case_path, c] = cases_.at(current_);
    InterruptWindow window;
    bool open = true;
    auto end = wait_for_worker(
        pid_, socket_, open, buffer_, window,
        [&](const std::vector<Frame>& frames) {
            if (const Frame* f = find_frame(frames, "size")) current_size_ = size_from_text(f->payload);
            return case_timeout_seconds(options_.timeouts, current_size_);
        },
        stop_requested, tick, {"round", "results"});
    const bool ended = end.reaped || end.timed_out || end.interrupted_by;
    if (ended) {
        pid_ = -1;  // reaped, or killed (and reaped where it could be)
        retire();
    }
    Turn turn;
    if (const Frame* round = find_frame(end.frames, "round"); round && !ended) {
        if (parse_round(round->payload, turn)) {
            turn.round = true;
            return turn;
        }
        retire();
        turn = Turn{};
        turn.ended.result = runner::shell_result(c, case_path);
        turn.ended.result.verdict = Verdict::error;
        turn.ended.result.reason = "the worker sent an unreadable round of measurements";
        return turn;
    }
    IsolatedCase& out = turn.ended;
    out.timeout_seconds = end.timeout_seconds;
    if (const Frame* results = find_frame(end.frames, "results")) {
        try {
            auto run = report::results_from_json(results->payload, "worker of " + c.name);
            if (run.cases.size() != 1)
                throw std::runtime_error("it holds " + std::to_string(run.cases.size()) + " cases, not one");
            out.result = std::move(run.cases.front());
        } catch (const std::exception& e) {
            retire();  // what else it says cannot be trusted either
            out.result = runner::shell_result(c, case_path);
            out.result.verdict = Verdict::error;
            out.result.reason = std::string("the worker sent an unreadable result: ") + e.what();
            out.result.wall_seconds = end.seconds;
            return turn;
        }
        if (!end.reaped) {
            // Out of memory inside the worker: the case is recorded as it said, and a fresh worker
            // takes the next case rather than one whose heaps are in an unknown state.
            if (out.result.reason.rfind("out of memory", 0) == 0) retire();
            return turn;
        }
        // The case finished and sent its result; the worker ended right afterwards.
        if (WIFEXITED(end.status) && WEXITSTATUS(end.status) == 0) return turn;
        const IsolatedCase after =
            case_after_end(c, case_path, end, options_.timeouts, current_size_.has_value(), oom_kills_before_, true);
        out.result.reason = after.result.reason + ", after the case had finished; the case itself: " +
                            std::string(result::to_string(out.result.verdict)) +
                            (out.result.reason.empty() ? "" : ": " + out.result.reason);
        out.result.verdict = after.result.verdict;
        return turn;
    }
    turn.ended =
        case_after_end(c, case_path, end, options_.timeouts, current_size_.has_value(), oom_kills_before_, false);
    return turn;
}

std::string describe_signal(int signal_number) {
    const char* abbrev = ::sigabbrev_np(signal_number);
    const char* what = ::sigdescr_np(signal_number);
    std::string s = abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal_number);
    if (what) s += std::string(" (") + what + ")";
    return s;
}

CaseResult run_case_guarded(const model::Case& c, const std::filesystem::path& case_path, runner::DevicePool& pool,
                            const runner::RunOptions& options) {
    return guarded(c, case_path, &pool, [&] { return runner::run_case(c, case_path, pool, options); });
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
    pid_ = start_worker(socket_, [this](int worker_end) { return worker_body(worker_end, cases_, options_); });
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
        [&](const std::vector<Frame>&) { return case_timeout_seconds(options_.timeouts, std::nullopt); }, nullptr, {},
        {"results"});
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
    current_ = index;
    current_size_.reset();
    oom_kills_before_ = cgroup_oom_kills();
    ensure_running();
    // A worker gone before it read the command shows up below, as a worker that ended.
    send_frame(socket_, "case", std::to_string(index));
    Turn turn = wait_turn(&stop_requested, tick);
    while (turn.round) {  // not interleaved: no rounds come; a stray one is answered, not waited on
        send_frame(socket_, "stop", "");
        turn = wait_turn(&stop_requested, tick);
    }
    return std::move(turn.ended);
}

Turn CaseWorker::start(size_t index, const volatile std::sig_atomic_t& stop_requested) {
    current_ = index;
    current_size_.reset();
    oom_kills_before_ = cgroup_oom_kills();
    ensure_running();
    send_frame(socket_, "case", std::to_string(index));
    return wait_turn(&stop_requested, {});
}

Turn CaseWorker::next_turn(bool more, const volatile std::sig_atomic_t& stop_requested) {
    send_frame(socket_, more ? "go" : "stop", "");
    return wait_turn(&stop_requested, {});
}

std::optional<std::string> CaseWorker::finish() {
    if (pid_ < 0) return std::nullopt;
    InterruptWindow window;
    ::shutdown(socket_, SHUT_WR);  // end of file for the worker: it tears its device down and exits
    bool open = true;
    auto end = wait_for_worker(
        pid_, socket_, open, buffer_, window,
        [&](const std::vector<Frame>&) { return case_timeout_seconds(options_.timeouts, std::nullopt); }, nullptr, {},
        {});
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

}  // namespace asb::isolation
