// Data-parallel loops of the reference. Internal to asb_reference.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace asb::reference {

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

}  // namespace asb::reference
