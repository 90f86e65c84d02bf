// The trace-and-compare step (runner/case_steps.hpp): pipelines for the case, every batch traced
// through every API it checks, the reference result of each batch, and the comparison.
#include <algorithm>
#include <chrono>
#include <optional>

#include "compare/compare.hpp"
#include "reference/positions.hpp"
#include "probes/shader_variants.hpp"
#include "runner/case_steps.hpp"
#include "runner/coverage.hpp"

namespace asb::runner {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// The device session's pipeline of `key`: an earlier case's when one created it, else made by
// `create` (with its shader modules), timed and counted in this case's ledger.
template <typename Pipeline, typename Create>
const Pipeline& session_pipeline(std::map<std::string, std::unique_ptr<Pipeline>>& session_pipelines,
                                 std::string key, result::WorkLedger& ledger, const Create& create) {
    if (auto it = session_pipelines.find(key); it != session_pipelines.end()) {
        ++ledger.pipelines_reused;
        return *it->second;
    }
    const auto start = Clock::now();
    std::unique_ptr<Pipeline> pipeline = create();
    ledger.pipeline_seconds += since(start);
    ++ledger.pipelines_created;
    if (pipeline->cache_hit()) ++ledger.pipeline_cache_hits;
    return *session_pipelines.emplace(std::move(key), std::move(pipeline)).first->second;
}

bool checks(const model::Case& c, model::Api api) {
    return std::find(c.check.apis.begin(), c.check.apis.end(), api) != c.check.apis.end();
}

std::unique_ptr<vk::Buffer> storage_buffer(CaseContext& ctx, const std::vector<uint32_t>& words) {
    return std::make_unique<vk::Buffer>(vk::make_buffer_with(ctx.device, ctx.session.commands,
                                                             std::as_bytes(std::span(words)),
                                                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
}

}  // namespace

CaseTracer::CaseTracer(CaseContext& ctx, const DeviceTlas& tlas)
    : ctx_(ctx),
      tlas_(tlas),
      needs_(probes::probe_needs(ctx.c, ctx.scene.has_aabbs, ctx.device.features().maintenance1)),
      shaders_(probes::shader_set(needs_)),
      apis_(ctx.c.check.apis),
      reference_cache_(ctx.options.cache_dir.empty() ? std::filesystem::path() : ctx.options.cache_dir / "reference",
                       ctx.ledger) {
    for (const auto& h : ctx.scene.sbt.hit_groups) {
        vk::HitGroupShaders g;
        g.procedural = h.intersection && needs_.intersection;
        g.intersection = g.procedural;
        g.closest_hit = h.closest_hit;
        g.any_hit = h.any_hit;
        g.any_hit_action = probes::any_hit_action_code(h.any_hit_action);
        groups_.push_back(g);
    }
    auto& r = ctx.result;
    for (const auto& item : coverage_items(ctx.c, needs_, ctx.scene.has_aabbs)) r.facts["covers:" + item] = "yes";
    // A ray-query stage the device cannot run is skipped with the reason; the case's other APIs run
    // (needed_features skips a case none of whose APIs can run).
    for (auto api : ctx.c.check.apis) {
        const std::string lacks = probes::query_stage_lacks(api, ctx.device.caps());
        if (lacks.empty()) continue;
        const std::string name(model::to_string(api));
        std::erase(apis_, api);
        r.facts["skipped:" + name] = "device lacks " + lacks + "; the case's other APIs ran";
        ctx.ledger.skipped.push_back(name + ": the device lacks " + lacks);
    }
    if (!checks(ctx.c, model::Api::pipeline)) ctx.ledger.skipped.push_back("ray-tracing pipeline: not asked for");
    if (!needs_.intersection) ctx.ledger.skipped.push_back("intersection shader: no AABB geometry reached");
    if (!needs_.any_hit) ctx.ledger.skipped.push_back("any-hit shader: no hit group asks for one");
    if (!needs_.builtins) ctx.ledger.skipped.push_back("built-in probes: not asked for");
    trace_options_.tolerances = ctx.c.check.tolerances;
    if (ctx.options.strict) trace_options_.tolerances.strict = true;
    trace_options_.sample = ctx.c.check.reference_sample;
    compare_options_.max_mismatching_rays = ctx.options.max_mismatches;
    if (ctx.options.strict) compare_options_.strict = true;
    if (ctx.c.stress) compare_options_.precision = &ctx.c.stress->precision_ulps;
}

const vk::RayTracingPipeline& CaseTracer::pipeline_for(uint32_t flags) {
    if (auto it = pipelines_.find(flags); it != pipelines_.end()) return *it->second;
    auto& ds = ctx_.session;
    vk::PipelineDescription d;
    d.hit_groups = groups_;
    d.miss_shaders = ctx_.scene.sbt.miss_shaders;
    d.flags = flags;
    d.bindings = {needs_.builtins, needs_.log, needs_.intersection, needs_.positions};
    d.push_constant_bytes = probes::pipeline_push_constant_bytes;
    const auto& shared =
        session_pipeline(ds.ray_tracing_pipelines, ray_tracing_pipeline_key(shaders_, d), ctx_.ledger, [&] {
            d.raygen = &ds.spirv.module(ctx_.device, shaders_.raygen);
            d.miss = &ds.spirv.module(ctx_.device, shaders_.miss);
            d.closest_hit = &ds.spirv.module(ctx_.device, shaders_.closest_hit);
            if (shaders_.any_hit) d.any_hit = &ds.spirv.module(ctx_.device, *shaders_.any_hit);
            if (shaders_.intersection) d.intersection = &ds.spirv.module(ctx_.device, *shaders_.intersection);
            return std::make_unique<vk::RayTracingPipeline>(ctx_.device, ds.commands, d, ds.pipeline_cache.handle());
        });
    return *pipelines_.emplace(flags, &shared).first->second;
}

probes::QueryProgram CaseTracer::query_program(model::Api api) {
    auto& ds = ctx_.session;
    probes::QueryProgram program;
    program.api = api;
    const std::string module_name = probes::query_module(api, needs_.log, needs_.positions);
    const auto bindings = probes::query_bindings(api, needs_);
    const uint32_t push = probes::ray_query_push_constant_bytes;
    const std::string key = compute_pipeline_key(module_name, bindings, push);
    auto module = [&](const std::string& name) { return &ds.spirv.module(ctx_.device, name); };
    switch (api) {
        case model::Api::ray_query:
            program.compute = &session_pipeline(ds.compute_pipelines, key, ctx_.ledger, [&] {
                return std::make_unique<vk::ComputePipeline>(ctx_.device, *module(module_name), bindings, push,
                                                             ds.pipeline_cache.handle());
            });
            break;
        case model::Api::ray_query_vertex:
        case model::Api::ray_query_fragment:
            program.graphics = &session_pipeline(ds.graphics_pipelines, key, ctx_.ledger, [&] {
                vk::GraphicsDescription d;
                const bool fragment = api == model::Api::ray_query_fragment;
                d.vertex = module(fragment ? "query_fullscreen.vert" : module_name);
                d.fragment = fragment ? module(module_name) : nullptr;
                d.bindings = bindings;
                d.push_constant_bytes = push;
                return std::make_unique<vk::GraphicsPipeline>(ctx_.device, d, ds.pipeline_cache.handle());
            });
            break;
        case model::Api::ray_query_raygen:
        case model::Api::ray_query_closest_hit:
            program.ray_tracing = &session_pipeline(ds.ray_tracing_pipelines, "query " + key, ctx_.ledger, [&] {
                vk::PipelineDescription d;
                const bool closest_hit = api == model::Api::ray_query_closest_hit;
                d.raygen = module(closest_hit ? "query_trigger.rgen" : module_name);
                d.miss = module("query_trigger.rmiss");
                if (closest_hit) {
                    d.closest_hit = module(module_name);
                    d.hit_groups = {vk::HitGroupShaders{}};
                }
                d.custom_bindings = bindings;
                d.push_constant_bytes = push;
                return std::make_unique<vk::RayTracingPipeline>(ctx_.device, ds.commands, d,
                                                                ds.pipeline_cache.handle());
            });
            if (closest_hit_trigger(api)) program.trigger = trigger_->tlas();
            break;
        case model::Api::pipeline:
            throw std::logic_error("query_program: the pipeline API");
    }
    return program;
}

bool CaseTracer::closest_hit_trigger(model::Api api) {
    if (api != model::Api::ray_query_closest_hit) return false;
    if (!trigger_)
        trigger_ = std::make_unique<probes::TriggerStructure>(ctx_.device, ctx_.session.commands, ctx_.session.scratch);
    return true;
}

void CaseTracer::trace_and_compare(const reference::SceneState& state, const std::string& suffix, bool timed) {
    aabb_table_.reset();
    positions_.reset();
    compare_options_.positions = nullptr;
    if (needs_.positions) {
        positions_ = reference::expected_positions(state);
        compare_options_.positions = &*positions_;
    }
    if (needs_.intersection) aabb_table_ = storage_buffer(ctx_, probes::aabb_table_words(state.blas_states, *state.instances));
    if (std::any_of(apis_.begin(), apis_.end(), model::is_ray_query)) {
        query_table_ = storage_buffer(ctx_, probes::aabb_table_words(state.blas_states, *state.instances));
        query_groups_ = storage_buffer(ctx_, probes::ray_query_hit_group_words(ctx_.scene.sbt.hit_groups));
    }
    for (const auto& batch : ctx_.scene.batches) {
        // One reference result per batch and state serves every API.
        std::optional<reference::ExpectedBatch> expected;
        for (auto api : apis_) trace_batch(state, batch, api, suffix, timed, expected);
    }
}

void CaseTracer::trace_batch(const reference::SceneState& state, const scene::RayBatch& batch, model::Api api,
                             const std::string& suffix, bool timed, std::optional<reference::ExpectedBatch>& expected) {
    const bool query = model::is_ray_query(api);
    if (query && batch.pipeline_flags != 0) {
        ctx_.ledger.skipped.push_back("ray query of batch " + batch.name +
                                      ": pipeline skip flags have no ray-query equivalent");
        return;
    }
    if (query && batch.per_ray()) {
        ctx_.ledger.skipped.push_back("ray query of batch " + batch.name +
                                      ": per-ray arguments are traced by the pipeline's raygen only");
        return;
    }
    // The device's view of the batch: itself, or a tampered copy (a test hook's).
    std::optional<scene::RayBatch> tampered;
    if (ctx_.options.tamper_device_arguments && !query) {
        tampered = batch;
        ctx_.options.tamper_device_arguments(*tampered);
    }
    const scene::RayBatch& device_batch = tampered ? *tampered : batch;
    std::unique_ptr<probes::BatchTracer> tracer;
    const void* pipeline = nullptr;
    if (query) {
        const probes::QueryProgram program = query_program(api);
        pipeline = program.compute ? static_cast<const void*>(program.compute)
                   : program.graphics ? static_cast<const void*>(program.graphics)
                                      : static_cast<const void*>(program.ray_tracing);
        tracer = std::make_unique<probes::BatchTracer>(ctx_.device, ctx_.session.commands, program, batch, needs_,
                                                       *query_table_, *query_groups_,
                                                       static_cast<uint32_t>(ctx_.scene.sbt.hit_groups.size()));
    } else {
        const vk::RayTracingPipeline& bound = pipeline_for(batch.pipeline_flags);
        pipeline = &bound;
        tracer = std::make_unique<probes::BatchTracer>(ctx_.device, ctx_.session.commands, bound, device_batch,
                                                       needs_, aabb_table_.get());
    }
    const VkAccelerationStructureKHR tlas = tlas_.structure.handle();
    if (!batch.rays.empty() && ctx_.session.dispatched_pipelines.insert(pipeline).second) {
        // A pipeline's first dispatch is one ray, its time counted as creating the pipeline (where
        // a driver compiles at first dispatch, as lavapipe does), so that the batch's trace is the
        // device tracing and nothing else.
        ctx_.ledger.pipeline_seconds += tracer->trace(tlas, 1).cpu_seconds;
    }
    auto once = tracer->trace(tlas);
    ctx_.device_seconds += once.device_seconds;
    auto records = tracer->read_back();
    if (ctx_.options.tamper_device_records) ctx_.options.tamper_device_records(records);
    const std::string name = batch.name + (query ? " [" + std::string(model::to_string(api)) + "]" : "");
    // The device's time for this batch: the median when the trace is timed, else the one trace.
    double trace_seconds = once.device_seconds;
    if (timed && ctx_.timed(model::Metric::trace)) {
        const double median = ctx_.time_metric(
            "trace:" + name + suffix,
            [&](uint32_t repetitions) { return submission_of(tracer->repeat(tlas, repetitions)); },
            [&](uint32_t repetitions) { return tracer->plain_loop(tlas, repetitions); });
        if (median > 0) {
            trace_seconds = median;
            ctx_.result.metrics["trace_rays_per_second:" + name + suffix] =
                static_cast<double>(batch.rays.size()) / median;
        }
    } else if (timed) {
        ctx_.record_single("trace:" + name, once.device_seconds, once.cpu_seconds);
    }
    ctx_.ledger.queries_issued += tracer->timestamps_issued();
    ctx_.ledger.queries_by_type["timestamp"] += tracer->timestamps_issued();

    const uint64_t computed_before = ctx_.ledger.reference_computed;
    if (!expected && batch.null_tlas) {
        // "A null acceleration structure descriptor results in the miss shader being invoked"
        // (docs/oracle.md R3): the reference traces the batch against no instance at all.
        static const std::vector<scene::Instance> no_instances;
        reference::SceneState none = state;
        none.instances = &no_instances;
        expected = reference::ReferenceScene(none).trace(batch, trace_options_);
    }
    if (!expected) expected = reference_cache_.get(state, batch, trace_options_);
    // The reference's cost (BVH build and trace) beside the device's trace of the same batch, per
    // checked ray: the reference must never dominate a run.
    const double checked = static_cast<double>(expected->rays.size());
    const double device_seconds_per_ray =
        batch.rays.empty() ? 0.0 : trace_seconds / static_cast<double>(batch.rays.size());
    std::optional<double> reference_seconds;
    if (ctx_.ledger.reference_computed != computed_before)
        reference_seconds = reference_cache_.last_compute_seconds();
    if (timed && ctx_.timed(model::Metric::reference) && !query)
        time_reference(state, batch, suffix, name, checked, device_seconds_per_ray, reference_seconds);
    if (reference_seconds && *reference_seconds > 0 && checked > 0) {
        ctx_.result.metrics["reference_rays_per_second:" + batch.name + suffix] = checked / *reference_seconds;
        if (device_seconds_per_ray > 0)
            ctx_.result.metrics["reference_over_trace_seconds:" + name + suffix] =
                (*reference_seconds / checked) / device_seconds_per_ray;
    }
    for (const auto& ray : expected->rays) {
        if (ray.candidate_count == 0 || ray.undefined) continue;
        ++misses_.rays_with_candidates;
        if (ray.ray < records.hits.size() && records.hits[ray.ray].outcome == probes::outcome_miss) ++misses_.missed;
    }
    compare::CompareOptions options = compare_options_;
    for (const auto& stated : ctx_.c.ray_batches)
        if (stated.name == batch.name) options.stated = &stated.expect;
    auto verdict = compare::compare_batch(*expected, batch, records, options);
    verdict.batch = name + suffix;
    ctx_.result.batches.push_back(std::move(verdict));
}

// check.timed "reference": repeated like a device timing, never from the cache. Like the device's,
// the repetitions build and trace into storage they own: the first allocates the BVH and the
// result, the others reuse them (fresh memory costs page faults, which the device's timings do not
// include either).
void CaseTracer::time_reference(const reference::SceneState& state, const scene::RayBatch& batch,
                                const std::string& suffix, const std::string& name, double checked,
                                double device_seconds_per_ray, std::optional<double>& reference_seconds) {
    std::unique_ptr<reference::ReferenceScene> timed_scene;
    reference::ExpectedBatch traced;
    std::vector<double> build_parts, trace_parts;  // of the repetitions that reused
    auto once = [&] {
        const auto start = Clock::now();
        const bool reused = timed_scene != nullptr;
        if (reused)
            timed_scene->rebuild(state);
        else
            timed_scene = std::make_unique<reference::ReferenceScene>(state);
        const double built = since(start);
        timed_scene->trace(batch, trace_options_, traced);
        const double seconds = since(start);
        if (reused) build_parts.push_back(built), trace_parts.push_back(seconds - built);
        return seconds;
    };
    const std::string metric = "reference:" + batch.name + suffix;
    const double median = ctx_.time_metric(metric, [&](uint32_t repetitions) {
        measure::Submission submission;
        for (uint32_t i = 0; i < repetitions; ++i) submission.device_seconds.push_back(once());
        for (double s : submission.device_seconds) submission.cpu_wall_seconds += s;
        return submission;
    }, {}, false);
    if (median > 0) reference_seconds = median;
    // The split, by the medians of its parts: the trace against the device's trace, and the BVH
    // build (which every batch of the same state shares).
    if (!trace_parts.empty() && checked > 0) {
        const double build_median = measure::median_of(build_parts);
        const double trace_median = measure::median_of(trace_parts);
        ctx_.result.metrics["reference_bvh_build_seconds:" + batch.name + suffix] = build_median;
        if (device_seconds_per_ray > 0 && trace_median > 0)
            ctx_.result.metrics["reference_trace_over_trace_seconds:" + name + suffix] =
                (trace_median / checked) / device_seconds_per_ray;
    }
}

}  // namespace asb::runner
