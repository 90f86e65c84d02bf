#include "vulkan/query_readback.hpp"

#include <cstring>
#include <stdexcept>

namespace asb::vk {
namespace {

// Bytes of a destination for `count` results: the offset before the first, a stride each, and
// one more stride of pattern after the last.
size_t destination_size(size_t count) {
    return query_read_offset + (count + 1) * query_read_stride;
}

std::vector<std::byte> filled(size_t size) {
    std::vector<std::byte> bytes(size);
    for (size_t i = 0; i < size; ++i) bytes[i] = query_fill_byte(i);
    return bytes;
}

uint64_t word_at(const std::byte* p, bool bits64) {
    if (bits64) {
        uint64_t v = 0;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    uint32_t v = 0;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// Decodes `count` results laid out as the specification's "Query Operation" memory layout gives
// (one value per acceleration-structure query, then the availability word, each 32 or 64 bits,
// query i at offset + i * stride) and counts the changed bytes outside those words.
void decode(const std::vector<std::byte>& bytes, size_t count, QueryRead& read) {
    const size_t word = read.mode.bits64 ? 8 : 4;
    const size_t words = read.mode.availability ? 2 : 1;
    std::vector<bool> written(bytes.size(), false);
    for (size_t i = 0; i < count; ++i) {
        const size_t at = query_read_offset + i * query_read_stride;
        read.values.push_back(word_at(bytes.data() + at, read.mode.bits64));
        if (read.mode.availability) read.availability.push_back(word_at(bytes.data() + at + word, read.mode.bits64));
        for (size_t b = 0; b < words * word; ++b) written[at + b] = true;
    }
    for (size_t i = 0; i < bytes.size(); ++i)
        if (!written[i] && bytes[i] != query_fill_byte(i)) ++read.bytes_changed;
}

QueryRead get_results(Device& device, const QueryPool& pool, uint32_t first, uint32_t count, QueryReadMode mode) {
    QueryRead read;
    read.mode = mode;
    std::vector<std::byte> bytes = filled(destination_size(count));
    read.result = device.fn().vkGetQueryPoolResults(device.handle(), pool.handle(), first, count,
                                                    bytes.size() - query_read_offset, bytes.data() + query_read_offset,
                                                    query_read_stride, mode.flags());
    if (read.result < 0) throw VulkanError(read.result, "vkGetQueryPoolResults (" + mode.name() + ")");
    decode(bytes, count, read);
    return read;
}

// Every copy mode in one submission, each into its own host-visible buffer filled first.
std::vector<QueryRead> copy_results(Device& device, Commands& commands, const QueryPool& pool, uint32_t count,
                                    const std::vector<QueryReadMode>& modes) {
    const size_t size = destination_size(count);
    const std::vector<std::byte> pattern = filled(size);
    std::vector<Buffer> buffers;
    for (size_t m = 0; m < modes.size(); ++m) {
        buffers.emplace_back(device, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
        if (!buffers.back().mapped()) throw std::runtime_error("query read-back buffer is not host-visible");
        // A host write before vkQueueSubmit is visible to the commands it submits.
        std::memcpy(buffers.back().mapped(), pattern.data(), size);
    }
    VkCommandBuffer cmd = commands.begin();
    for (size_t m = 0; m < modes.size(); ++m)
        device.fn().vkCmdCopyQueryPoolResults(cmd, pool.handle(), 0, count, buffers[m].handle(), query_read_offset,
                                              query_read_stride, modes[m].flags());
    // vkCmdCopyQueryPoolResults is a transfer write; the host reads its results.
    barrier(device, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
            VK_ACCESS_HOST_READ_BIT);
    commands.submit_and_wait("vkQueueSubmit (vkCmdCopyQueryPoolResults)");
    std::vector<QueryRead> reads;
    for (size_t m = 0; m < modes.size(); ++m) {
        QueryRead read;
        read.mode = modes[m];
        std::vector<std::byte> bytes(size);
        std::memcpy(bytes.data(), buffers[m].mapped(), size);
        decode(bytes, count, read);
        reads.push_back(std::move(read));
    }
    return reads;
}

}  // namespace

VkQueryResultFlags QueryReadMode::flags() const {
    VkQueryResultFlags f = 0;
    if (bits64) f |= VK_QUERY_RESULT_64_BIT;
    if (wait) f |= VK_QUERY_RESULT_WAIT_BIT;
    if (availability) f |= VK_QUERY_RESULT_WITH_AVAILABILITY_BIT;
    return f;
}

std::string QueryReadMode::name() const {
    return std::string(copy ? "copy" : "get") + (bits64 ? "/64" : "/32") + (wait ? "/wait" : "/-") +
           (availability ? "/availability" : "/-");
}

std::vector<QueryReadMode> all_query_read_modes() {
    std::vector<QueryReadMode> modes;
    for (bool copy : {false, true})
        for (bool bits64 : {false, true})
            for (bool wait : {false, true})
                for (bool availability : {false, true}) modes.push_back({copy, bits64, wait, availability});
    return modes;
}

std::byte query_fill_byte(size_t offset) {
    // Differs between neighbouring bytes and never repeats within a word, so a value written at a
    // shifted offset or with the wrong width shows.
    return static_cast<std::byte>(0xA5u ^ ((offset * 37u) & 0xFFu));
}

QueryReadback read_back_queries(Device& device, Commands& commands,
                                const std::vector<const AccelerationStructure*>& structures, VkQueryType type) {
    if (structures.empty()) throw std::logic_error("query read-back of no structures");
    const auto count = static_cast<uint32_t>(structures.size());
    QueryPool pool(device, type, count + 1);  // the last one stays reset and unwritten
    std::vector<VkAccelerationStructureKHR> handles;
    for (const auto* s : structures) handles.push_back(s->handle());
    VkCommandBuffer cmd = commands.begin();
    device.fn().vkCmdResetQueryPool(cmd, pool.handle(), 0, count + 1);
    cmd_build_barrier(device, cmd);
    device.fn().vkCmdWriteAccelerationStructuresPropertiesKHR(cmd, count, handles.data(), type, pool.handle(), 0);
    commands.submit_and_wait("vkQueueSubmit (acceleration structure property queries)");

    QueryReadback out;
    out.type = type;
    std::vector<QueryReadMode> copies;
    for (const QueryReadMode& mode : all_query_read_modes()) {
        if (mode.copy)
            copies.push_back(mode);
        else
            out.reads.push_back(get_results(device, pool, 0, count, mode));
    }
    for (auto& read : copy_results(device, commands, pool, count, copies)) out.reads.push_back(std::move(read));
    for (bool bits64 : {false, true})
        out.unavailable.push_back(get_results(device, pool, count, 1, {false, bits64, false, true}));
    return out;
}

}  // namespace asb::vk
