// The query read-back step (runner/case_steps.hpp): each query check.query_readback names is
// written for the structures the build made and read through every mode of vk::read_back_queries.
// Judged here (docs/oracle.md, R7.11): every mode gives the same value, each value is plausible
// against the sizes the build knows, every availability word is as the queries' state says, and
// no byte outside the result layout's words changed.
#include <algorithm>
#include <limits>

#include "runner/case_steps.hpp"
#include "vulkan/query_readback.hpp"

namespace asb::runner {
namespace {

// 2 * VK_UUID_SIZE, the serialized size and the deserialized size (spec, "Serialized acceleration
// structure header"); a top-level structure then has the handle count and the handles.
constexpr uint64_t serialized_header_bytes = 2 * VK_UUID_SIZE + 16;

struct Queried {
    std::string name;  // the scene BLAS's name, or "tlas"
    const vk::AccelerationStructure* structure = nullptr;
    VkDeviceSize built_size = 0;  // vkGetAccelerationStructureBuildSizesKHR's accelerationStructureSize
    bool top_level = false;
};

const char* query_name(model::StructureQuery q) {
    switch (q) {
        case model::StructureQuery::compacted_size:
            return "compacted_size";
        case model::StructureQuery::serialization_size:
            return "serialization_size";
        case model::StructureQuery::size:
            return "size";
        case model::StructureQuery::serialization_bottom_level_pointers:
            return "serialization_bottom_level_pointers";
    }
    return "?";
}

VkQueryType query_type(model::StructureQuery q) {
    switch (q) {
        case model::StructureQuery::compacted_size:
            return VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR;
        case model::StructureQuery::serialization_size:
            return VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_SIZE_KHR;
        case model::StructureQuery::size:
            return VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SIZE_KHR;
        case model::StructureQuery::serialization_bottom_level_pointers:
            return VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_BOTTOM_LEVEL_POINTERS_KHR;
    }
    return VK_QUERY_TYPE_MAX_ENUM;
}

// The structures a query is written for: the BLASes whose structure is still the one the build
// made, and the TLAS; compacted_size only where built with ALLOW_COMPACTION (VUID-03431),
// BOTTOM_LEVEL_POINTERS only on the TLAS
// (VUID-vkCmdWriteAccelerationStructuresPropertiesKHR-pAccelerationStructures-12425).
std::vector<Queried> queried_structures(const CaseContext& ctx, const std::vector<DeviceBlas>& blases,
                                        const DeviceTlas& tlas, model::StructureQuery q) {
    const auto compaction = static_cast<uint32_t>(VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_COMPACTION_BIT_KHR);
    std::vector<Queried> out;
    if (q != model::StructureQuery::serialization_bottom_level_pointers) {
        for (size_t i = 0; i < blases.size(); ++i) {
            const auto& sb = ctx.c.blases.at(i);
            if (!blases[i].structure || sb.compact || sb.serialize || sb.ops.clone) continue;
            if (q == model::StructureQuery::compacted_size && !(blases[i].inputs.flags & compaction)) continue;
            out.push_back({sb.name, blases[i].structure.get(), blases[i].sizes.acceleration_structure, false});
        }
    }
    if (q != model::StructureQuery::compacted_size || (tlas.inputs.flags & compaction))
        out.push_back({"tlas", &tlas.structure, tlas.sizes.acceleration_structure, true});
    return out;
}

// The value a 32-bit read must give for `value`: itself, or where it overflows, wrapped or
// saturated (spec: "the value may either wrap or saturate").
bool fits_32(uint64_t read, uint64_t value) {
    if (value <= std::numeric_limits<uint32_t>::max()) return read == value;
    return read == (value & 0xFFFFFFFFu) || read == std::numeric_limits<uint32_t>::max();
}

// Every mode against the 64-bit WAIT read of vkGetQueryPoolResults; appends what differs.
void check_agreement(const vk::QueryReadback& rb, const std::vector<uint64_t>& values, std::string& problems) {
    for (const auto& read : rb.reads) {
        const std::string mode = read.mode.name();
        if (read.result != VK_SUCCESS)
            problems += mode + " returned " + std::to_string(static_cast<int>(read.result)) +
                        " with every query available; ";
        for (size_t i = 0; i < values.size() && i < read.values.size(); ++i) {
            const bool ok = read.mode.bits64 ? read.values[i] == values[i] : fits_32(read.values[i], values[i]);
            if (!ok)
                problems += mode + " query " + std::to_string(i) + " = " + std::to_string(read.values[i]) +
                            ", get/64/wait/- = " + std::to_string(values[i]) + "; ";
        }
        for (size_t i = 0; i < read.availability.size(); ++i)
            if (read.availability[i] == 0) problems += mode + " query " + std::to_string(i) + " availability 0; ";
        if (read.bytes_changed > 0)
            problems += mode + " changed " + std::to_string(read.bytes_changed) + " byte(s) outside its result words; ";
    }
    for (const auto& read : rb.unavailable) {
        if (read.availability.empty() || read.availability[0] != 0)
            problems += "unwritten query read " + read.mode.name() + ": availability not 0; ";
        if (read.bytes_changed > 0)
            problems += "unwritten query read " + read.mode.name() + " changed " +
                        std::to_string(read.bytes_changed) + " byte(s) outside its result words; ";
    }
}

// Whether `value` is plausible for query `q` of structure `s`; appends why not.
void check_plausible(model::StructureQuery q, const Queried& s, uint64_t value, uint64_t handle_count,
                     std::string& problems) {
    const std::string what = std::string(query_name(q)) + " of " + s.name + " = " + std::to_string(value);
    switch (q) {
        case model::StructureQuery::compacted_size:
        case model::StructureQuery::size:
            if (value == 0 || value > s.built_size)
                problems += what + ", outside (0, " + std::to_string(s.built_size) + "] (the build size); ";
            break;
        case model::StructureQuery::serialization_size: {
            const uint64_t least = serialized_header_bytes + (s.top_level ? 8 + 8 * handle_count : 0);
            if (value < least) problems += what + ", less than its header's " + std::to_string(least) + " bytes; ";
            break;
        }
        case model::StructureQuery::serialization_bottom_level_pointers:
            break;  // implementation-dependent for a TLAS (spec, serialized header); bounds the size above
    }
}

}  // namespace

void run_query_readback(CaseContext& ctx, const std::vector<DeviceBlas>& blases, const DeviceTlas& tlas) {
    uint64_t handle_count = 0;  // the TLAS's BOTTOM_LEVEL_POINTERS, once read
    auto queries = ctx.c.check.query_readback;
    // The pointer count first: the TLAS's serialization size is bounded by it.
    std::stable_partition(queries.begin(), queries.end(), [](model::StructureQuery q) {
        return q == model::StructureQuery::serialization_bottom_level_pointers;
    });
    for (const model::StructureQuery q : queries) {
        const auto structures = queried_structures(ctx, blases, tlas, q);
        std::vector<const vk::AccelerationStructure*> handles;
        for (const auto& s : structures) handles.push_back(s.structure);
        const vk::QueryReadback rb =
            vk::read_back_queries(ctx.device, ctx.session.commands, handles, query_type(q));
        ctx.ledger.queries_issued += handles.size();
        ctx.ledger.queries_by_type[query_name(q)] += handles.size();

        const auto reference = std::find_if(rb.reads.begin(), rb.reads.end(), [](const vk::QueryRead& r) {
            return !r.mode.copy && r.mode.bits64 && r.mode.wait && !r.mode.availability;
        });
        const std::vector<uint64_t> values = reference->values;
        std::string problems;
        check_agreement(rb, values, problems);
        std::string listed;
        for (size_t i = 0; i < structures.size(); ++i) {
            check_plausible(q, structures[i], values[i], handle_count, problems);
            ctx.result.metrics["query:" + std::string(query_name(q)) + ":" + structures[i].name] =
                static_cast<double>(values[i]);
            listed += (listed.empty() ? "" : ", ") + structures[i].name + " " + std::to_string(values[i]);
        }
        if (q == model::StructureQuery::serialization_bottom_level_pointers) handle_count = values.back();
        std::string fact = std::to_string(structures.size()) + " structure(s) (" + listed + ") read through " +
                           std::to_string(rb.reads.size()) +
                           " modes (vkGetQueryPoolResults and vkCmdCopyQueryPoolResults, 32/64-bit, WAIT, "
                           "WITH_AVAILABILITY); an unwritten query read without WAIT returned " +
                           std::to_string(static_cast<int>(rb.unavailable.front().result)) +
                           (rb.unavailable.front().result == VK_NOT_READY ? " (VK_NOT_READY)" : "");
        fact += problems.empty() ? "; all modes agree, values plausible, pattern bytes untouched"
                                 : "; PROBLEMS: " + problems;
        ctx.result.facts["query_readback:" + std::string(query_name(q))] = fact;
        if (!problems.empty())
            ctx.result.reason += "query read-back of " + std::string(query_name(q)) + " violates R7.11: " + problems;
    }
}

}  // namespace asb::runner
