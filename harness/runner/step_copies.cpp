// The TLAS's copies (runner/case_steps.hpp): compaction, clone and the serialization round trip
// over BLASes that were deserialized themselves. Each copy is traced in place of the original and
// compared with the reference of the same state: a copy must trace as its source (R7.5, R7.6).
#include <algorithm>
#include <set>

#include "io/text_format.hpp"
#include "runner/case_steps.hpp"

namespace asb::runner {
namespace {

constexpr const char* tlas_name = "tlas";

// Traces `copy` in place of the TLAS, under the batch suffix "@tlas#<what>".
void trace_copy(DeviceTlas& tlas, vk::AccelerationStructure copy, CaseTracer& tracer,
                const reference::SceneState& state, const char* what) {
    tlas.structure = std::move(copy);
    tracer.trace_and_compare(state, std::string("@tlas#") + what, false);
}

vk::AccelerationStructure compact_tlas(CaseContext& ctx, const DeviceTlas& tlas, const vk::AccelerationStructure& src) {
    const VkDeviceSize compacted = ctx.builder.query(src, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR);
    ++ctx.ledger.queries_issued;
    ++ctx.ledger.queries_by_type["compacted_size"];
    auto copied = ctx.builder.compact(src, compacted, copy_timer(ctx, model::Metric::compaction, tlas_name));
    auto rec = build_record(tlas_name, "compact", tlas.inputs, tlas.sizes);
    rec.compacted_size = compacted;
    rec.device_seconds = copied.device_seconds;
    ctx.result.builds.push_back(rec);
    ctx.result.metrics["compaction_ratio:tlas"] =
        static_cast<double>(compacted) / static_cast<double>(tlas.sizes.acceleration_structure);
    if (compacted == tlas.sizes.acceleration_structure)
        ctx.result.facts["compaction:tlas"] =
            "compacted size equals the original size (" + std::to_string(compacted) + " bytes)";
    return std::move(copied.structure);
}

vk::AccelerationStructure clone_tlas(CaseContext& ctx, const DeviceTlas& tlas, const vk::AccelerationStructure& src) {
    auto copied = ctx.builder.clone(src, copy_timer(ctx, model::Metric::copy, tlas_name));
    auto rec = build_record(tlas_name, "clone", tlas.inputs, tlas.sizes);
    rec.device_seconds = copied.device_seconds;
    ctx.result.builds.push_back(rec);
    return std::move(copied.structure);
}

// The BLAS addresses that active instances reference: what the serialized header must list.
std::set<uint64_t> referenced_blases(const std::vector<scene::Instance>& instances,
                                     const std::vector<VkDeviceAddress>& blas_addresses) {
    std::set<uint64_t> out;
    for (const auto& instance : instances)
        if (instance.blas >= 0) out.insert(blas_addresses.at(static_cast<size_t>(instance.blas)));
    return out;
}

// Checks the header's bottom-level handles (R7.9): as a set, the referenced BLAS addresses; their
// count, the BOTTOM_LEVEL_POINTERS query where the device has maintenance1. Says what it found.
std::string check_header_handles(CaseContext& ctx, const vk::SerializedStructure& serialized,
                                 const std::set<uint64_t>& expected, const vk::AccelerationStructure& src) {
    const auto& handles = serialized.header.blas_handles;
    // R7.9: a zero handle stands for an inactive instance's null reference; the others are BLASes.
    std::set<uint64_t> listed(handles.begin(), handles.end());
    const bool has_null = listed.erase(0) > 0;
    std::string text = "header lists " + std::to_string(handles.size()) + " bottom-level handle(s), " +
                       std::to_string(listed.size()) + " distinct non-zero" + (has_null ? " and null ones" : "") +
                       "; ";
    if (listed == expected) {
        text += "as a set they equal the " + std::to_string(expected.size()) + " referenced BLAS address(es)";
    } else {
        text += "as a set they DIFFER from the " + std::to_string(expected.size()) + " referenced BLAS address(es)";
        ctx.result.reason += "serialized TLAS header's BLAS handles differ from the referenced BLASes (R7.9); ";
    }
    if (!ctx.device.features().maintenance1) {
        text += "; count not checked: the device lacks VK_KHR_ray_tracing_maintenance1 (no BOTTOM_LEVEL_POINTERS query)";
        return text;
    }
    const VkDeviceSize pointers =
        ctx.builder.query(src, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_BOTTOM_LEVEL_POINTERS_KHR);
    ++ctx.ledger.queries_issued;
    ++ctx.ledger.queries_by_type["serialization_bottom_level_pointers"];
    ctx.result.metrics["serialization_bottom_level_pointers:tlas"] = static_cast<double>(pointers);
    if (pointers == handles.size()) {
        text += "; the count equals the BOTTOM_LEVEL_POINTERS query (" + std::to_string(pointers) + ")";
    } else {
        text += "; the count DIFFERS from the BOTTOM_LEVEL_POINTERS query (" + std::to_string(pointers) + ")";
        ctx.result.reason += "serialized TLAS header's handle count differs from the BOTTOM_LEVEL_POINTERS query; ";
    }
    return text;
}

// Serializes the TLAS, then every BLAS it lists, deserializes the BLASes, patches the TLAS's
// header to their new addresses (as vkCmdCopyMemoryToAccelerationStructureKHR requires) and
// deserializes the TLAS over them; traced with `blases_out` (the deserialized BLASes) alive.
std::optional<vk::AccelerationStructure> serialize_tlas(CaseContext& ctx, const std::vector<DeviceBlas>& blases,
                                                        const DeviceTlas& tlas, const vk::AccelerationStructure& src,
                                                        std::vector<vk::AccelerationStructure>& blases_out) {
    auto serialized = ctx.builder.serialize(src, copy_timer(ctx, model::Metric::serialization, tlas_name));
    ++ctx.ledger.queries_issued;
    ++ctx.ledger.queries_by_type["serialization_size"];
    auto rec = build_record(tlas_name, "serialize", tlas.inputs, tlas.sizes);
    rec.serialized_size = serialized.memory.size;
    std::string fact = check_header_handles(ctx, serialized, referenced_blases(ctx.scene.tlas.instances,
                                                                               tlas.blas_addresses), src);
    const bool size_matches = serialized.header.serialized_size == serialized.memory.size;
    fact += std::string(", size field ") + (size_matches ? "matches" : "DIFFERS") + ", compatibility " +
            (serialized.compatible ? "COMPATIBLE" : "INCOMPATIBLE");
    if (!size_matches || !serialized.compatible) ctx.result.reason += "serialization header of tlas violates R7.6; ";

    // Each listed BLAS through its own round trip: the new structure, its old address -> its new.
    std::vector<std::pair<uint64_t, uint64_t>> patch;
    for (size_t i = 0; i < blases.size() && serialized.compatible; ++i) {
        const auto& b = blases[i];
        const auto& handles = serialized.header.blas_handles;
        if (!b.structure || std::find(handles.begin(), handles.end(), b.structure->address()) == handles.end())
            continue;
        auto round_trip = ctx.builder.serialize_round_trip(*b.structure);
        ctx.device_seconds += round_trip.serialize_seconds + round_trip.deserialize_seconds;
        ++ctx.ledger.queries_issued;
        ++ctx.ledger.queries_by_type["serialization_size"];
        if (!round_trip.deserialized) {
            fact += "; BLAS " + ctx.scene.blases[i].name + " could not be deserialized (INCOMPATIBLE)";
            ctx.result.facts["serialization:tlas"] = fact;
            ctx.result.reason += "a BLAS under the serialized TLAS could not be deserialized; ";
            return std::nullopt;
        }
        patch.emplace_back(b.structure->address(), round_trip.deserialized.address());
        blases_out.push_back(std::move(round_trip.deserialized));
    }
    fact += "; deserialized over " + std::to_string(patch.size()) + " deserialized BLAS(es), handles patched";
    ctx.result.facts["serialization:tlas"] = fact;
    if (!serialized.compatible || serialized.header.deserialized_size == 0) {
        ctx.result.builds.push_back(rec);
        return std::nullopt;
    }
    if (!ctx.builder.patch_blas_handles(serialized, patch)) {
        ctx.result.reason += "the serialized TLAS header lists a handle that is no BLAS of the case; ";
        ctx.result.builds.push_back(rec);
        return std::nullopt;
    }
    auto copied = ctx.builder.deserialize(serialized, src.type(), copy_timer(ctx, model::Metric::serialization, tlas_name));
    rec.device_seconds = serialized.serialize_seconds + copied.device_seconds;
    ctx.result.builds.push_back(rec);
    return std::move(copied.structure);
}

}  // namespace

void run_tlas_copies(CaseContext& ctx, const std::vector<DeviceBlas>& blases, DeviceTlas& tlas, CaseTracer& tracer,
                     const reference::SceneState& state) {
    const auto& st = ctx.scene.tlas;
    if (!st.compact && !st.ops.clone && !st.serialize) return;
    vk::AccelerationStructure original = std::move(tlas.structure);
    if (st.compact) trace_copy(tlas, compact_tlas(ctx, tlas, original), tracer, state, "compacted");
    if (st.ops.clone) trace_copy(tlas, clone_tlas(ctx, tlas, original), tracer, state, "clone");
    if (st.serialize) {
        std::vector<vk::AccelerationStructure> deserialized_blases;
        if (auto copy = serialize_tlas(ctx, blases, tlas, original, deserialized_blases))
            trace_copy(tlas, std::move(*copy), tracer, state, "deserialized");
    }
    tlas.structure = std::move(original);  // later updates and frames change the original
}

}  // namespace asb::runner
