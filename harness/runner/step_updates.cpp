// The steps that change built structures (runner/case_steps.hpp): BLAS updates against rebuilds,
// and TLAS frames; every changed state is traced and compared.
#include <algorithm>

#include "runner/case_steps.hpp"

namespace asb::runner {

namespace {

// Points the TLAS's reference to scene BLAS `i` at `address` and rebuilds it over the current
// instances (an in-place update keeps the address, but the TLAS's bounds must cover the moved
// geometry either way).
void rebuild_tlas_over(CaseContext& ctx, DeviceTlas& tlas, const reference::SceneState& state, size_t i,
                       VkDeviceAddress address) {
    if (tlas.blas_addresses.at(i) != address) {
        tlas.blas_addresses[i] = address;
        vk::update_tlas_instances(ctx.device, ctx.session.commands, tlas.inputs, *state.instances, tlas.blas_addresses);
    }
    ctx.device_seconds += ctx.builder.run_once(
        ctx.builder.build_command(tlas.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, tlas.structure));
}

// Degradation after k updates: the traces after the last update were timed
// ("trace:<batch>@<blas>#update<k>"); these are timed over a fresh build of the same inputs
// ("...#rebuilt<k>", checked like any state), and the ratio is "trace_after_updates_over_rebuilt:<batch>@<blas>".
void time_degradation(CaseContext& ctx, DeviceTlas& tlas, CaseTracer& tracer, reference::SceneState& state, size_t i,
                      const DeviceBlas& db, vk::AccelerationStructure& rebuilt) {
    const auto& sb = ctx.scene.blases[i];
    const std::string k = std::to_string(sb.updates.size());
    const std::string updated = "@" + sb.name + "#update" + k, fresh = "@" + sb.name + "#rebuilt" + k;
    ctx.device_seconds += ctx.builder.build(db.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, rebuilt);
    rebuild_tlas_over(ctx, tlas, state, i, rebuilt.address());
    tracer.trace_and_compare(state, fresh, true);
    rebuild_tlas_over(ctx, tlas, state, i, db.structure->address());
    for (const auto& [metric, stats] : ctx.result.timings) {
        if (!metric.starts_with("trace:") || !metric.ends_with(updated)) continue;
        const std::string batch = metric.substr(6, metric.size() - 6 - updated.size());
        const auto other = ctx.result.timings.find("trace:" + batch + fresh);
        if (other == ctx.result.timings.end() || other->second.median <= 0) continue;
        ctx.result.metrics["trace_after_updates_over_rebuilt:" + batch + "@" + sb.name] =
            stats.median / other->second.median;
    }
}

}  // namespace

// Each BLAS update step (MODE_UPDATE, in place or, with update_out_of_place, from the current
// structure into a second one) against a full rebuild of the same data into a structure kept across
// steps (so neither side pays for fresh memory). With "update" in check.timed both are timed; else
// each is measured once after one untimed run of it. An out-of-place update's source is traced
// again after the updated structure, against the reference of the state before the update: an
// update must not change its source. Where the case times traces, the traces after the last update
// are timed against those over a fresh build (time_degradation).
void run_blas_updates(CaseContext& ctx, std::vector<DeviceBlas>& blases, DeviceTlas& tlas, CaseTracer& tracer,
                      reference::SceneState& state) {
    const bool time_update = ctx.timed(model::Metric::update);
    const bool degradation = ctx.timed(model::Metric::trace);
    for (size_t i = 0; i < ctx.scene.blases.size(); ++i) {
        const auto& sb = ctx.scene.blases[i];
        auto& db = blases[i];
        // A deserialized (or cloned) copy was traced until now; the updates start from the
        // structure the build made, as VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03667 asks.
        if (db.update_source && !sb.updates.empty()) db.structure = std::move(db.update_source);
        const bool out_of_place = sb.ops.update_out_of_place;
        std::unique_ptr<vk::AccelerationStructure> rebuilt;
        std::shared_ptr<vk::AccelerationStructure> spare;  // an out-of-place update's destination
        for (size_t k = 0; k < sb.updates.size(); ++k) {
            const std::string step = sb.name + "#" + std::to_string(k + 1);
            auto inputs = vk::make_blas_inputs(ctx.device, ctx.session.commands, sb.updates[k], sb.build_flags);
            inputs.geometry_pointers = sb.ops.pointer_layout;
            auto sizes = vk::query_build_sizes(ctx.device, inputs);
            if (!rebuilt)
                rebuilt = std::make_unique<vk::AccelerationStructure>(
                    ctx.device, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, sizes.acceleration_structure);
            if (out_of_place && !spare)
                spare = std::make_shared<vk::AccelerationStructure>(
                    ctx.device, creation_type(sb.ops, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR),
                    std::max(sizes.acceleration_structure, db.structure->size()));
            vk::AccelerationStructure& dst = out_of_place ? *spare : *db.structure;
            const auto update = ctx.builder.build_command(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR,
                                                          db.structure.get(), dst);
            const auto rebuild =
                ctx.builder.build_command(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, *rebuilt);
            auto urec = build_record(sb.name, out_of_place ? "update_out_of_place" : "update", inputs, sizes);
            urec.device_seconds = ctx.builder.run_once(update);
            ctx.device_seconds += *urec.device_seconds;
            double update_seconds = 0, rebuild_seconds = 0;
            if (time_update) {
                update_seconds = ctx.time_metric("update:" + step, update);
                rebuild_seconds = ctx.time_metric("rebuild:" + step, rebuild);
            } else {
                ctx.builder.run_once(rebuild);  // warm-up: the update above already warmed its side
                update_seconds = ctx.builder.run_once(update);
                rebuild_seconds = ctx.builder.run_once(rebuild);
                ctx.device_seconds += update_seconds + 2 * rebuild_seconds;
            }
            if (rebuild_seconds > 0) ctx.result.metrics["update_over_rebuild:" + step] = update_seconds / rebuild_seconds;
            ctx.result.builds.push_back(urec);
            db.inputs = std::move(inputs);
            const scene::BlasState* before = state.blas_states[i];
            rebuild_tlas_over(ctx, tlas, state, i, dst.address());
            state.blas_states[i] = &sb.updates[k];
            tracer.trace_and_compare(state, "@" + sb.name + "#update" + std::to_string(k + 1),
                                     degradation && k + 1 == sb.updates.size());
            if (!out_of_place) continue;
            // The source, unchanged, traced again; the next step updates from the new structure
            // into this one.
            rebuild_tlas_over(ctx, tlas, state, i, db.structure->address());
            state.blas_states[i] = before;
            tracer.trace_and_compare(state, "@" + sb.name + "#source" + std::to_string(k + 1), false);
            std::swap(db.structure, spare);
            rebuild_tlas_over(ctx, tlas, state, i, db.structure->address());
            state.blas_states[i] = &sb.updates[k];
        }
        if (rebuilt && degradation) time_degradation(ctx, tlas, tracer, state, i, db, *rebuilt);
    }
}

// TLAS frames: new instance definitions (transforms, fields, BLAS references), as an update or a rebuild.
void run_tlas_frames(CaseContext& ctx, DeviceTlas& tlas, CaseTracer& tracer, reference::SceneState& state) {
    const auto& frames = ctx.scene.tlas.frames;
    const bool as_update = ctx.scene.tlas.frames_as_update;
    for (size_t f = 0; f < frames.size(); ++f) {
        vk::update_tlas_instances(ctx.device, ctx.session.commands, tlas.inputs, frames[f], tlas.blas_addresses);
        auto rec = build_record("tlas", as_update ? "update" : "build", tlas.inputs, tlas.sizes);
        rec.device_seconds = ctx.builder.build(
            tlas.inputs, as_update ? VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR : VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
            as_update ? &tlas.structure : nullptr, tlas.structure);
        ctx.device_seconds += *rec.device_seconds;
        ctx.result.builds.push_back(rec);
        state.instances = &frames[f];
        tracer.trace_and_compare(state, "@frame" + std::to_string(f + 1), false);
    }
}

}  // namespace asb::runner
