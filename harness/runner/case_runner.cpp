#include "runner/case_runner.hpp"

#include <algorithm>
#include <chrono>

#include "model/load_tables.hpp"
#include "probes/query_stages.hpp"
#include "runner/case_steps.hpp"
#include "runner/memory_estimate.hpp"
#include "scene/scene.hpp"

namespace asb::runner {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

template <class T>
bool contains(const std::vector<T>& v, const T& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
}

// The scene of the case, or the verdict that stops it: an input the case marks optional (a file
// another package installs, e.g. assimp-testmodels) may be absent on a machine: the case cannot run
// there, which is a skip, or with require_all a failure. Any other unreadable input is an error.
std::optional<scene::Scene> scene_of(const model::Case& c, const std::filesystem::path& case_path,
                                     const RunOptions& options, result::CaseResult& r) {
    try {
        return scene::build_scene(c, case_path.parent_path());
    } catch (const scene::SceneError& e) {
        const bool optional_absent = !e.missing_file.empty() && e.optional;
        r.verdict = !optional_absent ? result::Verdict::error
                    : options.require_all ? result::Verdict::failed
                                          : result::Verdict::skipped;
        r.reason = !optional_absent ? case_path.string() + ": " + e.pointer + ": " + e.message
                                    : "optional input " + e.missing_file + " is not installed on this machine (" +
                                          e.pointer + ")" + (options.require_all ? "; --require-all needs it" : "");
        return std::nullopt;
    }
}

std::string vertex_format_lack(model::VertexFormat format) {
    return "VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR for vertex format " +
           std::string(model::name_of(model::vertex_format_names, static_cast<uint32_t>(format)));
}

// Debian 12's validation layer (1.3.239) predates VK_KHR_ray_tracing_position_fetch: it knows
// neither the feature structure nor the SPIR-V capabilities, so it cannot judge a case that
// enables them. Such a case is exempt from --validate; its result says so and counts what the
// layer reported. Every other case is judged as before (its own logical device: needed_features).
void exempt_from_validation(result::CaseResult& r) {
    std::string note = "exempt from --validate: Debian 12's validation layer (1.3.239) predates "
                       "VK_KHR_ray_tracing_position_fetch; " +
                       std::to_string(r.validation_messages.size()) + " message(s) not judged";
    if (!r.validation_messages.empty()) note += ", first: " + r.validation_messages.front();
    r.facts["validation"] = note;
    r.validation_messages.clear();
}

}  // namespace

vk::DeviceFeatures needed_features(const model::Case& c, const vk::Capabilities& caps, std::string& missing) {
    vk::DeviceFeatures f;
    std::vector<std::string> lacks;
    auto require = [&](bool available, const char* what) {
        if (!available) lacks.push_back(what);
        return available;
    };
    for (auto feature : c.requires_features) {
        switch (feature) {
            case model::Feature::ray_tracing_pipeline:
                require(caps.ray_tracing_pipeline, "ray tracing pipeline");
                break;
            case model::Feature::ray_query:
                f.ray_query = require(caps.ray_query, "ray query");
                break;
            case model::Feature::position_fetch:
                f.position_fetch = require(caps.position_fetch, "VK_KHR_ray_tracing_position_fetch");
                break;
            case model::Feature::ray_tracing_maintenance1:
                f.maintenance1 = require(caps.maintenance1, "VK_KHR_ray_tracing_maintenance1");
                break;
            case model::Feature::primitive_culling:
                f.primitive_culling = require(caps.primitive_culling, "rayTraversalPrimitiveCulling");
                break;
            case model::Feature::host_commands:
                require(caps.host_commands, "accelerationStructureHostCommands");
                break;
            case model::Feature::indirect_build:
                require(caps.indirect_build, "accelerationStructureIndirectBuild");
                break;
        }
    }
    for (const auto& b : c.ray_batches) {
        if (b.launch.null_acceleration_structure)
            f.null_descriptor = require(caps.null_descriptor, "VK_EXT_robustness2 nullDescriptor");
        if (b.launch.command == model::LaunchCommand::indirect)
            f.trace_rays_indirect = require(caps.trace_rays_indirect, "rayTracingPipelineTraceRaysIndirect");
        if (b.launch.command == model::LaunchCommand::indirect2) {
            f.trace_rays_indirect2 =
                require(caps.trace_rays_indirect2,
                        "rayTracingPipelineTraceRaysIndirect2 (VK_KHR_ray_tracing_maintenance1)");
            f.maintenance1 = f.maintenance1 || f.trace_rays_indirect2;
            // VUID-vkCmdTraceRaysIndirect2KHR-rayTracingPipelineTraceRaysIndirect2-03637 asks only for
            // the indirect2 feature, but the validation layer here checks rayTracingPipelineTraceRaysIndirect
            // for it: enabled too where present, so that --validate judges the driver, not the layer.
            f.trace_rays_indirect = f.trace_rays_indirect || caps.trace_rays_indirect;
        }
        if (model::any_ray_flags(b.per_ray, b.flags) & (model::ray_flag::skip_triangles | model::ray_flag::skip_aabbs))
            f.primitive_culling =
                require(caps.primitive_culling, "rayTraversalPrimitiveCulling (Skip* ray flags)");
        // VUID-VkRayTracingPipelineCreateInfoKHR-rayTraversalPrimitiveCulling-03596/03597
        if (b.pipeline_flags & (model::pipeline_flag::skip_triangles | model::pipeline_flag::skip_aabbs))
            f.primitive_culling =
                require(caps.primitive_culling, "rayTraversalPrimitiveCulling (pipeline skip flags)");
    }
    // A case whose other APIs can run still runs them where a ray-query stage cannot (CaseTracer
    // records that stage as skipped with the reason); one none of whose APIs can run skips.
    std::vector<std::string> stage_lacks;
    bool runnable = false;
    for (auto api : c.check.apis) {
        const std::string lack = probes::query_stage_lacks(api, caps);
        if (lack.empty()) {
            probes::enable_query_stage(api, f);
            runnable = true;
        } else {
            stage_lacks.push_back(std::string(model::to_string(api)) + ": " + lack);
        }
    }
    if (!runnable)
        for (const auto& l : stage_lacks) lacks.push_back(l);
    // Each optional vertex format a triangle geometry names, as the device reports it (R7.2); a
    // required one is used as it is (a device without it breaks the spec, which the case shows).
    for (const auto& g : c.geometries) {
        const auto* t = std::get_if<model::TriangleGeometry>(&g.data);
        if (!t || model::vertex_format_info(t->vertex_format).required) continue;
        const auto format = static_cast<uint32_t>(t->vertex_format);
        if (std::find(caps.vertex_formats.begin(), caps.vertex_formats.end(), format) == caps.vertex_formats.end() &&
            !contains(lacks, vertex_format_lack(t->vertex_format)))
            lacks.push_back(vertex_format_lack(t->vertex_format));
    }
    for (auto q : c.check.query_readback)
        if (q == model::StructureQuery::size || q == model::StructureQuery::serialization_bottom_level_pointers)
            f.maintenance1 = require(caps.maintenance1, q == model::StructureQuery::size
                                                            ? "VK_KHR_ray_tracing_maintenance1 (query_readback size)"
                                                            : "VK_KHR_ray_tracing_maintenance1 (query_readback "
                                                              "serialization_bottom_level_pointers)");
    // The serialized TLAS header's handle count is checked against the BOTTOM_LEVEL_POINTERS query
    // wherever the device has it.
    if (c.tlas.serialize && caps.maintenance1) f.maintenance1 = true;
    // The positions probe set fetches through VK_KHR_ray_tracing_position_fetch (shaders/position_fetch.py).
    if (contains(c.check.probes, model::ProbeSet::positions) && !f.position_fetch)
        f.position_fetch = require(caps.position_fetch, "VK_KHR_ray_tracing_position_fetch (check.probes \"positions\")");
    // gl_CullMaskEXT is recorded wherever the device can report it.
    if (contains(c.check.probes, model::ProbeSet::builtins) && caps.maintenance1) f.maintenance1 = true;
    missing.clear();
    for (const auto& l : lacks) missing += (missing.empty() ? "device lacks " : ", ") + l;
    return f;
}

std::vector<std::string> timed_metric_names(const model::Case& c) {
    std::vector<std::string> names;
    auto timed = [&](model::Metric m) { return contains(c.check.timed, m); };
    if (timed(model::Metric::blas_build)) {
        for (const auto& b : c.blases) names.push_back("blas_build:" + b.name);
        if (c.blases.size() > 1) names.insert(names.end(), {"blas_build_batched", "blas_build_one_call_each"});
    }
    if (timed(model::Metric::compaction))
        for (const auto& b : c.blases)
            if (b.compact) names.push_back("compact:" + b.name);
    if (timed(model::Metric::serialization))
        for (const auto& b : c.blases)
            if (b.serialize) names.insert(names.end(), {"serialize:" + b.name, "deserialize:" + b.name});
    if (timed(model::Metric::copy))
        for (const auto& b : c.blases)
            if (b.ops.clone) names.push_back("clone:" + b.name);
    if (timed(model::Metric::compaction) && c.tlas.compact) names.push_back("compact:tlas");
    if (timed(model::Metric::copy) && c.tlas.ops.clone) names.push_back("clone:tlas");
    if (timed(model::Metric::serialization) && c.tlas.serialize)
        names.insert(names.end(), {"serialize:tlas", "deserialize:tlas"});
    if (timed(model::Metric::tlas_build)) names.push_back("tlas_build");
    if (timed(model::Metric::trace))
        for (const auto& b : c.ray_batches)
            for (auto api : c.check.apis)
                if (api == model::Api::pipeline || b.pipeline_flags == 0)
                    names.push_back("trace:" + b.name +
                                    (model::is_ray_query(api) ? " [" + std::string(model::to_string(api)) + "]" : ""));
    if (timed(model::Metric::reference))
        for (const auto& b : c.ray_batches) names.push_back("reference:" + b.name);
    if (timed(model::Metric::update))
        for (const auto& b : c.blases)
            for (size_t k = 0; k < b.updates.size(); ++k)
                for (const char* kind : {"update:", "rebuild:"}) names.push_back(kind + b.name + "#" + std::to_string(k + 1));
    // Degradation after k updates: every timed trace again after the last update and over a rebuild.
    if (timed(model::Metric::trace))
        for (const auto& b : c.blases) {
            if (b.updates.empty()) continue;
            const std::string k = std::to_string(b.updates.size());
            for (const auto& batch : c.ray_batches)
                for (auto api : c.check.apis)
                    if (api == model::Api::pipeline || batch.pipeline_flags == 0)
                        for (const char* state : {"#update", "#rebuilt"})
                            names.push_back("trace:" + batch.name + (api == model::Api::ray_query ? " [ray_query]" : "") +
                                            "@" + b.name + state + k);
        }
    return names;
}

CaseResult shell_result(const model::Case& c, const std::filesystem::path& case_path) {
    CaseResult r;
    r.name = c.name;
    r.file = case_path.string();
    r.tier = std::string(model::to_string(c.tier));
    r.tags = c.tags;
    r.load_warnings = c.load_warnings;
    return r;
}

CaseResult run_case(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                    const RunOptions& options, const std::function<void(const scene::Scene&)>& scene_built) {
    const auto wall_start = Clock::now();
    CaseResult r = shell_result(c, case_path);
    auto stop = [&] {
        r.wall_seconds = since(wall_start);
        return std::move(r);
    };

    std::string missing;
    const vk::DeviceFeatures features = needed_features(c, pool.physical().caps, missing);
    if (!missing.empty()) {
        r.verdict = result::Verdict::skipped;
        r.reason = missing;
        return stop();
    }
    const MemoryEstimate estimate = estimate_memory(c, case_path.parent_path());
    r.ledger.estimated_device_bytes = estimate.device_bytes;
    r.ledger.estimated_host_bytes = estimate.host_bytes;
    const auto& caps = pool.physical().caps;
    if (auto refusal = memory_refusal(estimate, {caps.largest_device_local_heap, host_available_bytes(), caps.is_cpu,
                                                 options.memory_limit_bytes})) {
        r.verdict = result::Verdict::skipped;
        r.reason = *refusal;
        return stop();
    }
    std::optional<scene::Scene> s = scene_of(c, case_path, options, r);
    if (!s) return stop();
    if (scene_built) scene_built(*s);
    for (const auto& batch : s->batches)  // the case says where an aimed point is not exact
        if (batch.inexact_targets > 0)
            r.metrics["aimed_inexact_targets:" + batch.name] = static_cast<double>(batch.inexact_targets);

    DeviceSession& ds = pool.session(features);
    const uint64_t bytes_before = ds.device.bytes_allocated.load();
    const uint64_t modules_before = ds.spirv.modules_created();
    CaseContext ctx(c, *s, ds, options, r);

    std::vector<DeviceBlas> blases = build_blases(ctx);
    time_batched_builds(ctx, blases);
    DeviceTlas tlas = build_tlas(ctx, blases);
    run_query_readback(ctx, blases, tlas);
    CaseTracer tracer(ctx, tlas);
    reference::SceneState state = reference::initial_state(*s);
    tracer.trace_and_compare(state, "", true);
    run_tlas_copies(ctx, blases, tlas, tracer, state);
    run_blas_updates(ctx, blases, tlas, tracer, state);
    run_tlas_frames(ctx, tlas, tracer, state);

    r.ledger.shaders_compiled = ds.spirv.modules_created() - modules_before;
    r.ledger.bytes_allocated = ds.device.bytes_allocated.load() - bytes_before;
    r.validation_messages = pool.instance().validation_messages().drain();
    if (features.position_fetch && pool.instance().validation_enabled()) exempt_from_validation(r);
    conclude(ctx, tracer.misses());
    r.device_seconds = ctx.device_seconds;
    r.harness_overhead_seconds = std::max(0.0, since(wall_start) - r.device_seconds);
    return stop();
}

}  // namespace asb::runner
