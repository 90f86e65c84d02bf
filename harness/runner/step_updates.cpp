// The steps that change built structures (runner/case_steps.hpp): BLAS updates against rebuilds,
// and TLAS frames; every changed state is traced and compared.
#include "runner/case_steps.hpp"

namespace asb::runner {

// Each BLAS update step (MODE_UPDATE, in place) against a full rebuild of the same data into a
// structure kept across steps (so neither side pays for fresh memory). With "update" in
// check.timed both are timed; else each is measured once after one untimed run of it.
void run_blas_updates(CaseContext& ctx, std::vector<DeviceBlas>& blases, DeviceTlas& tlas, CaseTracer& tracer,
                      reference::SceneState& state) {
    const bool time_update = ctx.timed(model::Metric::update);
    const auto tlas_build =
        ctx.builder.build_command(tlas.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, tlas.structure);
    for (size_t i = 0; i < ctx.scene.blases.size(); ++i) {
        const auto& sb = ctx.scene.blases[i];
        auto& db = blases[i];
        std::unique_ptr<vk::AccelerationStructure> rebuilt;
        for (size_t k = 0; k < sb.updates.size(); ++k) {
            const std::string step = sb.name + "#" + std::to_string(k + 1);
            auto inputs = vk::make_blas_inputs(ctx.device, ctx.session.commands, sb.updates[k], sb.build_flags);
            auto sizes = vk::query_build_sizes(ctx.device, inputs);
            if (!rebuilt)
                rebuilt = std::make_unique<vk::AccelerationStructure>(
                    ctx.device, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, sizes.acceleration_structure);
            const auto update = ctx.builder.build_command(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR,
                                                          db.structure.get(), *db.structure);
            const auto rebuild =
                ctx.builder.build_command(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, *rebuilt);
            auto urec = build_record(sb.name, "update", inputs, sizes);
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
            // The TLAS refers to the BLAS by address, which an in-place update keeps; rebuild it so
            // its bounds cover the moved geometry.
            ctx.device_seconds += ctx.builder.run_once(tlas_build);
            state.blas_states[i] = &sb.updates[k];
            tracer.trace_and_compare(state, "@" + sb.name + "#update" + std::to_string(k + 1), false);
        }
    }
}

// TLAS frames: new instance transforms, as an update or a rebuild.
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
