// Acceleration-structure property queries read back every way the specification offers: through
// vkGetQueryPoolResults and vkCmdCopyQueryPoolResults, each with and without VK_QUERY_RESULT_64_BIT,
// VK_QUERY_RESULT_WAIT_BIT and VK_QUERY_RESULT_WITH_AVAILABILITY_BIT, into destinations filled with
// a known byte pattern first. This layer reports what each read wrote; the runner judges it
// (runner/step_queries.cpp). Knows nothing of JSON or of cases.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vulkan/acceleration.hpp"

namespace asb::vk {

// One way of reading a query pool's results.
struct QueryReadMode {
    bool copy = false;          // vkCmdCopyQueryPoolResults into a buffer; else vkGetQueryPoolResults
    bool bits64 = false;        // VK_QUERY_RESULT_64_BIT
    bool wait = false;          // VK_QUERY_RESULT_WAIT_BIT
    bool availability = false;  // VK_QUERY_RESULT_WITH_AVAILABILITY_BIT

    VkQueryResultFlags flags() const;
    std::string name() const;  // "get/64/wait/availability", "copy/32/-/-"
};

// The 16 modes: 2 commands x 32/64 bits x WAIT x WITH_AVAILABILITY.
std::vector<QueryReadMode> all_query_read_modes();

// What one read wrote, per query: its value and, with WITH_AVAILABILITY, its availability word;
// and how many bytes of the destination outside the words the result layout writes differ from
// the pattern the destination was filled with (before the first result, between results, after
// the last one).
struct QueryRead {
    QueryReadMode mode;
    VkResult result = VK_SUCCESS;  // what vkGetQueryPoolResults returned (VK_SUCCESS for a copy)
    std::vector<uint64_t> values;
    std::vector<uint64_t> availability;  // empty unless mode.availability
    uint64_t bytes_changed = 0;
};

struct QueryReadback {
    VkQueryType type = VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR;
    std::vector<QueryRead> reads;  // one per mode of all_query_read_modes(), over the written queries
    // The query after the written ones, reset and never written, read with vkGetQueryPoolResults
    // without WAIT and with WITH_AVAILABILITY, in 32 and 64 bits (vkCmdCopyQueryPoolResults may
    // only read available queries: VUID-vkCmdCopyQueryPoolResults-None-08752). Its value word is
    // undefined; its availability word must be zero.
    std::vector<QueryRead> unavailable;
};

// Bytes between the start of a destination and the first result, and between results: room for a
// 64-bit value and a 64-bit availability word, and pattern bytes on every side.
inline constexpr size_t query_read_offset = 16;
inline constexpr size_t query_read_stride = 32;

// The byte a destination holds at `offset` before a read.
std::byte query_fill_byte(size_t offset);

// Writes the `type` property of each of `structures` (query i: structures[i]; every one built
// before this call) into one pool, then reads the results back through every mode.
QueryReadback read_back_queries(Device& device, Commands& commands,
                                const std::vector<const AccelerationStructure*>& structures, VkQueryType type);

}  // namespace asb::vk
