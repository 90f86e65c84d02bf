// Data-parallel loops of the reference and its pool of ordered chunks. Internal to asb_reference.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace asb::reference {

// The least items a range of parallel_ranges takes, below which starting a thread costs more
// than it saves: for loops that do little an item (copies, bounds, sort passes) and for those
// that do more (decoding, Morton codes, leaf boxes).
inline constexpr size_t grain_light = 65536;
inline constexpr size_t grain_heavy = 16384;

// The threads the reference uses when not told otherwise: one per hardware thread.
inline unsigned default_thread_count() {
    return std::max(1u, std::thread::hardware_concurrency());
}

// Calls fn(thread, begin, end) once per thread over contiguous ranges that split [0, count), with
// no fewer than `grain` items a range (so small inputs stay on the calling thread). Ranges are
// disjoint, so fn may write the items of its range without locks; `thread` is below
// default_thread_count(). The first exception a range
// throws is rethrown here once every range has ended. Returns the number of ranges.
template <typename Fn>
unsigned parallel_ranges(size_t count, size_t grain, Fn&& fn) {
    const size_t by_grain = std::max<size_t>(1, count / std::max<size_t>(grain, 1));
    const auto ranges = static_cast<unsigned>(std::min<size_t>(default_thread_count(), by_grain));
    auto range = [&](unsigned k) { fn(k, count * k / ranges, count * (k + 1) / ranges); };
    if (ranges == 1) {
        range(0);
        return 1;
    }
    std::vector<std::exception_ptr> errors(ranges);
    std::vector<std::thread> pool;
    for (unsigned k = 1; k < ranges; ++k)
        pool.emplace_back([&, k] {
            try {
                range(k);
            } catch (...) {
                errors[k] = std::current_exception();
            }
        });
    try {
        range(0);
    } catch (...) {
        errors[0] = std::current_exception();
    }
    for (auto& t : pool) t.join();
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return ranges;
}

// Runs work(state, c) once for every chunk c of [0, chunks) on `threads` threads (the calling
// one among them; each has its own default-constructed State, reused from chunk to chunk), each
// thread taking the next chunk in turn; and commit(c, result) for every chunk, in increasing c,
// one at a time, with result what work returned for c (a reference into the state, valid until
// that thread's next chunk). So what the commits build does not depend on the thread count or
// the timing, and a result is copied only when its chunk finishes before those ahead of it have
// been committed (it then waits in `pending`).
template <typename State, typename Work, typename Commit>
void ordered_chunks(size_t chunks, unsigned threads, Work&& work, Commit&& commit) {
    using Result = std::remove_cvref_t<std::invoke_result_t<Work&, State&, size_t>>;
    std::vector<Result> pending(chunks);
    std::vector<uint8_t> finished(chunks, 0);
    size_t next_to_commit = 0;
    std::mutex commit_mutex;
    auto commit_ready = [&]() {  // with commit_mutex held
        while (next_to_commit < chunks && finished[next_to_commit]) {
            commit(next_to_commit, std::as_const(pending[next_to_commit]));
            pending[next_to_commit] = Result{};  // its storage is freed
            ++next_to_commit;
        }
    };
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        State state;
        for (size_t c = next++; c < chunks; c = next++) {
            const Result& result = work(state, c);
            std::unique_lock lock(commit_mutex);
            if (c == next_to_commit) {
                commit(c, result);
                ++next_to_commit;
                commit_ready();
                continue;
            }
            lock.unlock();
            pending[c] = result;
            lock.lock();
            finished[c] = 1;
            commit_ready();
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

}  // namespace asb::reference
