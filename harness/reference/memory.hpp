// Large buffers of the reference (results, serialized bytes). Internal to asb_reference.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <sys/mman.h>

namespace asb::reference {

// Reserves `count` elements and asks for transparent huge pages over them: fewer page faults,
// which are costly in virtual machines. Advisory only; without THP support this does nothing.
template <typename T>
void reserve_huge(std::vector<T>& v, size_t count) {
    v.reserve(count);
    constexpr uintptr_t huge = uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<uintptr_t>(v.data());
    const uintptr_t first = (begin + huge - 1) & ~(huge - 1);
    const uintptr_t last = (begin + count * sizeof(T)) & ~(huge - 1);
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

// Appends [first, last) to `v`; when it must grow, the new storage is reserved as above, twice as
// large (amortised constant time per element, as push_back).
template <typename T>
void append_huge(std::vector<T>& v, const T* first, const T* last) {
    const auto count = static_cast<size_t>(last - first);
    if (v.size() + count > v.capacity()) {
        std::vector<T> grown;
        reserve_huge(grown, std::max(2 * v.capacity(), v.size() + count));
        grown.insert(grown.end(), v.begin(), v.end());
        v.swap(grown);
    }
    v.insert(v.end(), first, last);
}

}  // namespace asb::reference
