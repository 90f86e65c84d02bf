// The structure steps of a case: BLAS builds with their compaction, serialization and clone,
// batched builds, and the TLAS build (runner/case_steps.hpp).
#include <algorithm>

#include "io/text_format.hpp"
#include "runner/case_steps.hpp"

namespace asb::runner {
namespace {

// The timer of a copy sequence: each operation timed as "<operation>:<blas>" when the case times
// `metric`, else run once (and counted).
void compact(CaseContext& ctx, const scene::Blas& sb, DeviceBlas& db) {
    const VkDeviceSize compacted =
        ctx.builder.query(*db.structure, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR);
    ++ctx.ledger.queries_issued;
    ++ctx.ledger.queries_by_type["compacted_size"];
    auto copied = ctx.builder.compact(*db.structure, compacted, copy_timer(ctx, model::Metric::compaction, sb.name));
    db.structure = std::make_shared<vk::AccelerationStructure>(std::move(copied.structure));  // the original goes
    auto crec = build_record(sb.name, "compact", db.inputs, db.sizes);
    crec.compacted_size = compacted;
    crec.device_seconds = copied.device_seconds;
    ctx.result.builds.push_back(crec);
    ctx.result.metrics["compaction_ratio:" + sb.name] =
        static_cast<double>(compacted) / static_cast<double>(db.sizes.acceleration_structure);
    if (compacted == db.sizes.acceleration_structure)
        ctx.result.facts["compaction:" + sb.name] =
            "compacted size equals the original size (" + std::to_string(compacted) + " bytes)";
}

void serialize(CaseContext& ctx, const scene::Blas& sb, DeviceBlas& db) {
    auto ser = ctx.builder.serialize_round_trip(*db.structure, copy_timer(ctx, model::Metric::serialization, sb.name));
    ctx.ledger.queries_issued += 1;
    ++ctx.ledger.queries_by_type["serialization_size"];
    auto srec = build_record(sb.name, "serialize", db.inputs, db.sizes);
    srec.serialized_size = ser.serialized_size;
    srec.device_seconds = ser.serialize_seconds + ser.deserialize_seconds;
    ctx.result.builds.push_back(srec);
    const auto& caps = ctx.device.caps();
    ctx.result.facts["serialization:" + sb.name] =
        std::string("driver UUID in header ") +
        (ser.header_driver_uuid_matches ? "matches"
                                        : "DIFFERS (header " + io::hex_bytes(ser.header_driver_uuid) + ", device " +
                                              io::hex_bytes(caps.driver_uuid) + ")") +
        ", size field " + (ser.header_size_matches ? "matches" : "DIFFERS") + ", compatibility " +
        (ser.compatible ? "COMPATIBLE" : "INCOMPATIBLE");
    if (!ser.header_driver_uuid_matches || !ser.header_size_matches || !ser.compatible)
        ctx.result.reason += "serialization header of " + sb.name + " violates R7.6; ";
    if (!ser.deserialized) return;
    if (!sb.updates.empty()) db.update_source = db.structure;  // the updates start from a built structure
    db.structure = std::make_shared<vk::AccelerationStructure>(std::move(ser.deserialized));
}

void clone(CaseContext& ctx, const scene::Blas& sb, DeviceBlas& db) {
    auto copied = ctx.builder.clone(*db.structure, copy_timer(ctx, model::Metric::copy, sb.name));
    db.structure = std::make_shared<vk::AccelerationStructure>(std::move(copied.structure));  // the original goes
    auto rec = build_record(sb.name, "clone", db.inputs, db.sizes);
    rec.device_seconds = copied.device_seconds;
    ctx.result.builds.push_back(rec);
}

// The gap before and between shared structures: each starts at a non-zero offset, a multiple of
// 256 (VUID-VkAccelerationStructureCreateInfoKHR-offset-03734), with garbage on both sides.
constexpr VkDeviceSize shared_gap = 256;

// One buffer for every structure with `shared_buffer` (the TLAS's size from inputs of the same
// count), filled with seeded garbage before any structure is created in it.
void prepare_shared_buffer(CaseContext& ctx, const std::vector<DeviceBlas>& blases) {
    VkDeviceSize total = shared_gap;
    for (size_t i = 0; i < blases.size(); ++i)
        if (ctx.scene.blases[i].ops.shared_buffer)
            total += vk::align_up(blases[i].sizes.acceleration_structure, 256) + shared_gap;
    const auto& st = ctx.scene.tlas;
    if (st.ops.shared_buffer) {
        const std::vector<VkDeviceAddress> none(blases.size(), 0);
        const auto inputs = vk::make_tlas_inputs(ctx.device, ctx.session.commands, st.instances, none, st.build_flags,
                                                 st.ops.pointer_layout, st.primitive_offset);
        total += vk::align_up(vk::query_build_sizes(ctx.device, inputs).acceleration_structure, 256) + shared_gap;
    }
    if (total == shared_gap) return;
    ctx.shared_structures = std::make_shared<vk::Buffer>(
        ctx.device, total, VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    std::vector<std::byte> garbage(total);
    uint32_t x = 0x9E3779B9u;
    for (auto& b : garbage) {
        x = x * 1664525u + 1013904223u;
        b = static_cast<std::byte>(x >> 24);
    }
    vk::upload(ctx.device, ctx.session.commands, *ctx.shared_structures, garbage);
    ctx.shared_next = shared_gap;
    ctx.result.facts["shared_buffer"] = std::to_string(total) + "-byte buffer filled with garbage; structures at " +
                                        "256-aligned offsets from " + std::to_string(shared_gap);
}

// A new structure for a build: in the shared buffer where the case asks, else in a buffer of its own.
std::shared_ptr<vk::AccelerationStructure> new_structure(CaseContext& ctx, const model::StructureOps& ops,
                                                         VkAccelerationStructureTypeKHR level, VkDeviceSize size) {
    const VkAccelerationStructureTypeKHR type = creation_type(ops, level);
    if (!ops.shared_buffer) return std::make_shared<vk::AccelerationStructure>(ctx.device, type, size);
    auto structure = std::make_shared<vk::AccelerationStructure>(ctx.device, type, size, ctx.shared_structures,
                                                                 ctx.shared_next);
    ctx.shared_next += vk::align_up(size, 256) + shared_gap;
    return structure;
}

}  // namespace

vk::OperationTimer copy_timer(CaseContext& ctx, model::Metric metric, const std::string& structure) {
    return [&ctx, metric, structure](const char* operation, const vk::RepeatedCommand& command) {
        if (ctx.timed(metric)) return ctx.time_metric(std::string(operation) + ":" + structure, command);
        const double seconds = ctx.builder.run_once(command);
        ctx.device_seconds += seconds;
        return seconds;
    };
}

VkAccelerationStructureTypeKHR creation_type(const model::StructureOps& ops, VkAccelerationStructureTypeKHR level) {
    return ops.create_generic ? VK_ACCELERATION_STRUCTURE_TYPE_GENERIC_KHR : level;
}

result::BuildRecord build_record(const std::string& structure, const char* operation, const vk::BuildInputs& inputs,
                                 const vk::BuildSizes& sizes) {
    result::BuildRecord r;
    r.structure = structure;
    r.operation = operation;
    r.build_flags = inputs.flags;
    r.geometry_count = static_cast<uint32_t>(inputs.geometries.size());
    r.primitive_count = inputs.primitive_count;
    r.acceleration_structure_size = sizes.acceleration_structure;
    r.build_scratch_size = sizes.build_scratch;
    r.update_scratch_size = sizes.update_scratch;
    return r;
}

std::vector<DeviceBlas> build_blases(CaseContext& ctx) {
    const bool time_blas = ctx.timed(model::Metric::blas_build);
    auto& ds = ctx.session;
    std::vector<DeviceBlas> blases(ctx.scene.blases.size());
    for (size_t i = 0; i < ctx.scene.blases.size(); ++i) {
        const auto& sb = ctx.scene.blases[i];
        blases[i].inputs = vk::make_blas_inputs(ctx.device, ds.commands, sb.built, sb.build_flags);
        blases[i].inputs.geometry_pointers = sb.ops.pointer_layout;
        blases[i].sizes = vk::query_build_sizes(ctx.device, blases[i].inputs);
    }
    prepare_shared_buffer(ctx, blases);
    for (size_t i = 0; i < ctx.scene.blases.size(); ++i) {
        const auto& sb = ctx.scene.blases[i];
        auto& db = blases[i];
        auto rec = build_record(sb.name, "build", db.inputs, db.sizes);
        // A BLAS that nothing measures or changes is shared with earlier cases of identical input.
        const bool shareable = !time_blas && !sb.compact && !sb.serialize && !sb.ops.clone && !sb.ops.shared_buffer &&
                               sb.updates.empty();
        if (shareable) {
            if (auto it = ds.blas_by_content.find(sb.content_hash); it != ds.blas_by_content.end()) {
                db.structure = it->second;
                ++ctx.ledger.structures_reused;
                rec.operation = "reused";
                ctx.result.builds.push_back(rec);
                continue;
            }
        }
        db.structure =
            new_structure(ctx, sb.ops, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, db.sizes.acceleration_structure);
        const auto build = ctx.builder.build_command(db.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                                     nullptr, *db.structure);
        rec.device_seconds = ctx.builder.run_once(build);
        ctx.device_seconds += *rec.device_seconds;
        ++ctx.ledger.structures_built;
        if (time_blas) {
            const double median = ctx.time_metric("blas_build:" + sb.name, build);
            if (median > 0)
                ctx.result.metrics["blas_build_triangles_per_second:" + sb.name] =
                    static_cast<double>(db.inputs.primitive_count) / median;
        }
        if (db.inputs.primitive_count > 0)
            ctx.result.metrics["bytes_per_primitive:" + sb.name] =
                static_cast<double>(db.sizes.acceleration_structure) / static_cast<double>(db.inputs.primitive_count);
        ctx.result.builds.push_back(rec);
        if (shareable) ds.blas_by_content.emplace(sb.content_hash, db.structure);
        if (sb.compact)
            compact(ctx, sb, db);
        else
            ctx.ledger.skipped.push_back("compaction of " + sb.name + ": not asked for");
        if (sb.serialize) serialize(ctx, sb, db);
        if (sb.ops.clone) clone(ctx, sb, db);
    }
    return blases;
}

void time_batched_builds(CaseContext& ctx, const std::vector<DeviceBlas>& blases) {
    if (!ctx.timed(model::Metric::blas_build) || blases.size() < 2) return;
    // Into structures of their own (the traced ones may be compacted), each build with its own
    // scratch region so that neither variant needs barriers between builds.
    std::vector<vk::AccelerationStructure> targets;
    targets.reserve(blases.size());
    std::vector<const vk::BuildInputs*> inputs;
    std::vector<vk::AccelerationStructure*> dsts;
    uint64_t primitives = 0;
    for (const auto& db : blases) {
        targets.emplace_back(ctx.device, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                             db.sizes.acceleration_structure);
        inputs.push_back(&db.inputs);
        dsts.push_back(&targets.back());
        primitives += db.inputs.primitive_count;
    }
    const double batched = ctx.time_metric("blas_build_batched", ctx.builder.batched_build_command(inputs, dsts, true));
    const double each =
        ctx.time_metric("blas_build_one_call_each", ctx.builder.batched_build_command(inputs, dsts, false));
    if (batched > 0) {
        ctx.result.metrics["batched_build_speedup"] = each / batched;
        ctx.result.metrics["blas_build_batched_triangles_per_second"] = static_cast<double>(primitives) / batched;
    }
    if (each > 0)
        ctx.result.metrics["blas_build_one_call_each_triangles_per_second"] = static_cast<double>(primitives) / each;
}

DeviceTlas build_tlas(CaseContext& ctx, const std::vector<DeviceBlas>& blases) {
    DeviceTlas tlas;
    std::vector<scene::Instance> device_instances = ctx.scene.tlas.instances;
    if (ctx.options.tamper_device_instances) ctx.options.tamper_device_instances(device_instances);
    for (const auto& b : blases) tlas.blas_addresses.push_back(b.structure ? b.structure->address() : 0);
    const auto& st = ctx.scene.tlas;
    tlas.inputs = vk::make_tlas_inputs(ctx.device, ctx.session.commands, device_instances, tlas.blas_addresses,
                                       st.build_flags, st.ops.pointer_layout, st.primitive_offset,
                                       st.instances_written_late);
    tlas.sizes = vk::query_build_sizes(ctx.device, tlas.inputs);
    tlas.structure = std::move(
        *new_structure(ctx, st.ops, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, tlas.sizes.acceleration_structure));
    auto rec = build_record("tlas", "build", tlas.inputs, tlas.sizes);
    const auto build = ctx.builder.build_command(tlas.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr,
                                                 tlas.structure);
    if (st.instances_written_late) {
        // The instances (zeros until now) written into their mapped memory after the build was
        // recorded and before it was submitted; not timed.
        rec.operation = "build_instances_written_late";
        ctx.builder.build_then_write(tlas.inputs, tlas.structure, [&] {
            vk::update_tlas_instances(ctx.device, ctx.session.commands, tlas.inputs, device_instances,
                                      tlas.blas_addresses);
        });
    } else {
        rec.device_seconds = ctx.builder.run_once(build);
        ctx.device_seconds += *rec.device_seconds;
    }
    ++ctx.ledger.structures_built;
    ctx.result.builds.push_back(rec);
    if (ctx.timed(model::Metric::tlas_build)) {
        const double median = ctx.time_metric("tlas_build", build);
        if (median > 0)
            ctx.result.metrics["tlas_build_instances_per_second"] =
                static_cast<double>(tlas.inputs.primitive_count) / median;
    }
    return tlas;
}

}  // namespace asb::runner
