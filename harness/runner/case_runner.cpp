#include "runner/case_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

#include "compare/compare.hpp"
#include "io/atomic_file.hpp"
#include "measure/repeat.hpp"
#include "measure/statistics.hpp"
#include "probes/shader_variants.hpp"
#include "reference/reference.hpp"
#include "runner/coverage.hpp"
#include "scene/scene.hpp"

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
                                 std::string key, WorkLedger& ledger, const Create& create) {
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

template <class T>
bool contains(const std::vector<T>& v, const T& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
}

std::string hex64(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

// One BLAS on the device: its inputs for the current state and the structure traced.
struct DeviceBlas {
    vk::BuildInputs inputs;
    vk::BuildSizes sizes;
    std::shared_ptr<vk::AccelerationStructure> structure;
};

// Records one build of `inputs` into `dst` and returns its GPU time.
double timed_build(DeviceSession& ds, const vk::BuildInputs& inputs, VkBuildAccelerationStructureModeKHR mode,
                   const vk::AccelerationStructure* src, vk::AccelerationStructure& dst,
                   VkDeviceSize scratch_size, double* cpu_seconds = nullptr) {
    VkDeviceAddress scratch = ds.scratch.reserve(scratch_size);
    vk::Timestamps ts(ds.device, 1);
    auto start = Clock::now();
    VkCommandBuffer cmd = ds.commands.begin();
    ts.reset(cmd);
    vk::cmd_build_barrier(ds.device, cmd);
    uint32_t t = ts.begin(cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR);
    vk::cmd_build(ds.device, cmd, inputs, mode, src, dst, scratch);
    ts.end(cmd, t, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR);
    ds.commands.submit_and_wait("vkQueueSubmit (acceleration structure build)");
    if (cpu_seconds) *cpu_seconds = since(start);
    return ts.seconds().at(0);
}

BuildRecord build_record(const std::string& structure, const char* operation, const vk::BuildInputs& inputs,
                         const vk::BuildSizes& sizes) {
    BuildRecord r;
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

std::vector<VkDeviceAddress> blas_addresses(const std::vector<DeviceBlas>& blases) {
    std::vector<VkDeviceAddress> out;
    for (const auto& b : blases) out.push_back(b.structure ? b.structure->address() : 0);
    return out;
}

// The reference result of one trace, from the disk cache when the same inputs were traced before.
class ReferenceCache {
  public:
    ReferenceCache(std::filesystem::path dir, WorkLedger& ledger) : dir_(std::move(dir)), ledger_(ledger) {}

    reference::ExpectedBatch get(const reference::SceneState& state, const scene::RayBatch& batch,
                                 const reference::TraceOptions& options) {
        uint64_t key = reference::content_key(state, batch, options);
        auto path = dir_.empty() ? std::filesystem::path() : dir_ / (hex64(key) + ".bin");
        if (!path.empty()) {
            std::ifstream in(path, std::ios::binary);
            if (in) {
                std::vector<char> data((std::istreambuf_iterator<char>(in)), {});
                try {
                    auto expected = reference::from_bytes(std::as_bytes(std::span(data)));
                    if (expected.content_key == key) {
                        ++ledger_.reference_cache_hits;
                        return expected;
                    }
                } catch (const std::exception&) {  // stale or damaged: recompute and replace
                }
            }
        }
        const auto compute_start = Clock::now();
        // The BVHs are rebuilt whenever the traced state changes (a BLAS update, a TLAS frame).
        if (!scene_ || state.blas_states != scene_blas_states_ || state.instances != scene_instances_) {
            scene_ = std::make_unique<reference::ReferenceScene>(state);
            scene_blas_states_ = state.blas_states;
            scene_instances_ = state.instances;
        }
        auto expected = scene_->trace(batch, options);
        expected.content_key = key;  // what the cached file is looked up by
        last_compute_seconds_ = since(compute_start);
        ++ledger_.reference_computed;
        ledger_.reference_seconds += last_compute_seconds_;
        if (!path.empty()) {
            auto bytes = reference::to_bytes(expected);
            std::string content(reinterpret_cast<const char*>(bytes.data()), bytes.size());
            try {
                io::write_file_atomically(path, content, io::Durability::cache);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "asbench: warning: reference cache not written: %s\n", e.what());
            }
        }
        return expected;
    }

    // Seconds the last computed result took (BVH build and trace; not the cache file I/O).
    double last_compute_seconds() const { return last_compute_seconds_; }

  private:
    double last_compute_seconds_ = 0;
    std::filesystem::path dir_;
    WorkLedger& ledger_;
    std::unique_ptr<reference::ReferenceScene> scene_;
    std::vector<const scene::BlasState*> scene_blas_states_;
    const std::vector<scene::Instance>* scene_instances_ = nullptr;
};

// A stress case's error statistics and violation counts over all its batches, as metrics
// "stress:<series>/<what>:<x>" that the report plots against x.
// Rays whose reference has any candidate (certain or ambiguous), and how many of those missed.
struct MissCount {
    uint64_t rays_with_candidates = 0;
    uint64_t missed = 0;
};

void emit_stress_metrics(const model::StressPoint& point, const MissCount& misses, CaseResult& r) {
    char x[32];
    std::snprintf(x, sizeof x, "%.9g", point.x);
    auto key = [&](const char* what) { return "stress:" + point.series + "/" + what + ":" + x; };
    uint64_t failures = 0, watertight = 0;
    double t_max_ulps = 0, t_p99_ulps = 0, bary_max_abs = 0;
    for (const auto& b : r.batches) {
        failures += b.failures;
        watertight += b.watertight_violations;
        if (auto it = b.errors.find("t"); it != b.errors.end()) {
            t_max_ulps = std::max(t_max_ulps, it->second.max_ulps);
            t_p99_ulps = std::max(t_p99_ulps, it->second.p99_ulps);
        }
        if (auto it = b.errors.find("barycentrics"); it != b.errors.end())
            bary_max_abs = std::max(bary_max_abs, it->second.max_abs);
    }
    r.metrics[key("t_error_max_ulps")] = t_max_ulps;
    r.metrics[key("t_error_p99_ulps")] = t_p99_ulps;
    r.metrics[key("barycentric_error_max")] = bary_max_abs;
    r.metrics[key("failures")] = static_cast<double>(failures);
    r.metrics[key("watertight_violations")] = static_cast<double>(watertight);
    if (misses.rays_with_candidates > 0)
        r.metrics[key("miss_rate")] =
            static_cast<double>(misses.missed) / static_cast<double>(misses.rays_with_candidates);
}

// Whether `file` lies inside `folder` (both made absolute).
bool is_within(const std::filesystem::path& file, const std::filesystem::path& folder) {
    auto rel = std::filesystem::absolute(file).lexically_normal().lexically_relative(
        std::filesystem::absolute(folder).lexically_normal());
    return !rel.empty() && *rel.begin() != "..";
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
                require(
                    false,
                    "a GL_EXT_ray_tracing_position_fetch probe (Debian 12's glslang 12 cannot compile it)");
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
        }
    }
    for (const auto& b : c.ray_batches) {
        if (b.flags & (model::ray_flag::skip_triangles | model::ray_flag::skip_aabbs))
            f.primitive_culling =
                require(caps.primitive_culling, "rayTraversalPrimitiveCulling (Skip* ray flags)");
        // VUID-VkRayTracingPipelineCreateInfoKHR-rayTraversalPrimitiveCulling-03596/03597
        if (b.pipeline_flags & (model::pipeline_flag::skip_triangles | model::pipeline_flag::skip_aabbs))
            f.primitive_culling =
                require(caps.primitive_culling, "rayTraversalPrimitiveCulling (pipeline skip flags)");
    }
    // A case that checks both APIs still runs its pipeline part where ray query is missing
    // (run_case records the ray-query part as skipped); one that checks ray query alone skips.
    if (contains(c.check.apis, model::Api::ray_query))
        f.ray_query = contains(c.check.apis, model::Api::pipeline) ? caps.ray_query
                                                                   : require(caps.ray_query, "ray query");
    // gl_CullMaskEXT is recorded wherever the device can report it.
    if (contains(c.check.probes, model::ProbeSet::builtins) && caps.maintenance1) f.maintenance1 = true;
    missing.clear();
    for (const auto& l : lacks) missing += (missing.empty() ? "device lacks " : ", ") + l;
    return f;
}

std::vector<std::string> timed_metric_names(const model::Case& c) {
    std::vector<std::string> names;
    if (contains(c.check.timed, model::Metric::blas_build)) {
        for (const auto& b : c.blases) names.push_back("blas_build:" + b.name);
        if (c.blases.size() > 1)
            names.insert(names.end(), {"blas_build_batched", "blas_build_one_call_each"});
    }
    if (contains(c.check.timed, model::Metric::tlas_build)) names.push_back("tlas_build");
    if (contains(c.check.timed, model::Metric::trace))
        for (const auto& b : c.ray_batches) names.push_back("trace:" + b.name);
    if (contains(c.check.timed, model::Metric::reference))
        for (const auto& b : c.ray_batches) names.push_back("reference:" + b.name);
    if (contains(c.check.timed, model::Metric::update))
        for (const auto& b : c.blases)
            for (size_t k = 0; k < b.updates.size(); ++k)
                for (const char* kind : {"update:", "rebuild:"})
                    names.push_back(kind + b.name + "#" + std::to_string(k + 1));
    return names;
}

CaseResult run_case(const model::Case& c, const std::filesystem::path& case_path, DevicePool& pool,
                    const RunOptions& options, const std::function<void(const scene::Scene&)>& scene_built) {
    const auto wall_start = Clock::now();
    CaseResult r;
    r.name = c.name;
    r.file = case_path.string();
    r.tier = std::string(model::to_string(c.tier));
    r.tags = c.tags;

    std::string missing;
    const auto& caps = pool.physical().caps;
    vk::DeviceFeatures features = needed_features(c, caps, missing);
    if (!missing.empty()) {
        r.verdict = Verdict::skipped;
        r.reason = missing;
        r.wall_seconds = since(wall_start);
        return r;
    }

    scene::Scene s;
    try {
        s = scene::build_scene(c, case_path.parent_path());
    } catch (const scene::SceneError& e) {
        // A file installed by a package (an absolute path, e.g. assimp-testmodels) may be absent
        // on a machine: the case cannot run there, which is a skip. A missing file of the
        // suite's own (relative to the case) is an error.
        bool installed_file_absent = !e.missing_file.empty() &&
                                     std::filesystem::path(e.missing_file).is_absolute() &&
                                     !is_within(e.missing_file, case_path.parent_path());
        r.verdict = installed_file_absent ? Verdict::skipped : Verdict::error;
        r.reason = installed_file_absent ? "input file " + e.missing_file +
                                               " is not installed on this machine (" + e.pointer + ")"
                                         : case_path.string() + ": " + e.pointer + ": " + e.message;
        r.wall_seconds = since(wall_start);
        return r;
    }
    if (scene_built) scene_built(s);

    DeviceSession& ds = pool.session(features);
    vk::Device& dev = ds.device;
    const uint64_t bytes_before = dev.bytes_allocated.load();
    const uint64_t modules_before = ds.spirv.modules_created();
    WorkLedger& ledger = r.ledger;
    double device_seconds = 0;

    measure::RepeatOptions repeat;
    repeat.target_relative_error = options.target_relative_error;
    repeat.time_budget_seconds = options.time_budget_seconds;
    repeat.warmups = options.warmups;
    auto measure_metric = [&](const std::string& name, const std::function<measure::Sample()>& run_once) {
        return options.measure ? options.measure(name, run_once)
                               : measure::measure_adaptively(run_once, repeat);
    };
    const bool time_blas = contains(c.check.timed, model::Metric::blas_build);
    const bool time_tlas = contains(c.check.timed, model::Metric::tlas_build);
    const bool time_trace = contains(c.check.timed, model::Metric::trace);
    const bool time_reference = contains(c.check.timed, model::Metric::reference);

    // BLASes.
    std::vector<DeviceBlas> blases(s.blases.size());
    for (size_t i = 0; i < s.blases.size(); ++i) {
        const auto& sb = s.blases[i];
        auto& db = blases[i];
        db.inputs = vk::make_blas_inputs(dev, ds.commands, sb.built, sb.build_flags);
        db.sizes = vk::query_build_sizes(dev, db.inputs);
        auto rec = build_record(sb.name, "build", db.inputs, db.sizes);
        const bool shareable = !time_blas && !sb.compact && !sb.serialize && sb.updates.empty();
        if (shareable) {
            auto it = ds.blas_by_content.find(sb.content_hash);
            if (it != ds.blas_by_content.end()) {
                db.structure = it->second;
                ++ledger.structures_reused;
                rec.operation = "reused";
                r.builds.push_back(rec);
                continue;
            }
        }
        db.structure = std::make_shared<vk::AccelerationStructure>(
            dev, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, db.sizes.acceleration_structure);
        rec.device_seconds = timed_build(ds, db.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                         nullptr, *db.structure, db.sizes.build_scratch);
        device_seconds += *rec.device_seconds;
        ++ledger.structures_built;
        if (time_blas) {
            auto stats = measure_metric("blas_build:" + sb.name, [&] {
                double cpu = 0;
                double gpu = timed_build(ds, db.inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                         nullptr, *db.structure, db.sizes.build_scratch, &cpu);
                return measure::Sample{gpu, cpu};
            });
            device_seconds += stats.time_spent;
            if (stats.median > 0)
                r.metrics["blas_build_triangles_per_second:" + sb.name] =
                    static_cast<double>(db.inputs.primitive_count) / stats.median;
            r.timings["blas_build:" + sb.name] = std::move(stats);
        }
        if (db.inputs.primitive_count > 0)
            r.metrics["bytes_per_primitive:" + sb.name] =
                static_cast<double>(db.sizes.acceleration_structure) /
                static_cast<double>(db.inputs.primitive_count);
        r.builds.push_back(rec);
        if (shareable) ds.blas_by_content.emplace(sb.content_hash, db.structure);

        if (sb.compact) {
            VkDeviceSize compacted = vk::query_property(
                dev, ds.commands, *db.structure, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR);
            ++ledger.queries_issued;
            ++ledger.queries_by_type["compacted_size"];
            double copy_seconds = 0;
            auto compacted_as = std::make_shared<vk::AccelerationStructure>(
                vk::compact(dev, ds.commands, *db.structure, compacted, &copy_seconds));
            db.structure = std::move(compacted_as);  // the original is destroyed here
            auto crec = build_record(sb.name, "compact", db.inputs, db.sizes);
            crec.compacted_size = compacted;
            crec.device_seconds = copy_seconds;
            device_seconds += copy_seconds;
            r.builds.push_back(crec);
            double ratio =
                static_cast<double>(compacted) / static_cast<double>(db.sizes.acceleration_structure);
            r.metrics["compaction_ratio:" + sb.name] = ratio;
            if (compacted == db.sizes.acceleration_structure)
                r.facts["compaction:" + sb.name] =
                    "compacted size equals the original size (" + std::to_string(compacted) + " bytes)";
        } else {
            ledger.skipped.push_back("compaction of " + sb.name + ": not asked for");
        }
        if (sb.serialize) {
            auto ser = vk::serialize_round_trip(dev, ds.commands, *db.structure);
            ledger.queries_issued += 1;
            ++ledger.queries_by_type["serialization_size"];
            auto srec = build_record(sb.name, "serialize", db.inputs, db.sizes);
            srec.serialized_size = ser.serialized_size;
            srec.device_seconds = ser.serialize_seconds + ser.deserialize_seconds;
            r.builds.push_back(srec);
            r.facts["serialization:" + sb.name] =
                std::string("driver UUID in header ") +
                (ser.header_driver_uuid_matches
                     ? "matches"
                     : "DIFFERS (header " + hex_string(ser.header_driver_uuid, VK_UUID_SIZE) + ", device " +
                           hex_string(caps.driver_uuid, VK_UUID_SIZE) + ")") +
                ", size field " + (ser.header_size_matches ? "matches" : "DIFFERS") + ", compatibility " +
                (ser.compatible ? "COMPATIBLE" : "INCOMPATIBLE");
            if (!ser.header_driver_uuid_matches || !ser.header_size_matches || !ser.compatible)
                r.reason += "serialization header of " + sb.name + " violates R7.6; ";
            if (ser.deserialized)
                db.structure = std::make_shared<vk::AccelerationStructure>(std::move(ser.deserialized));
        }
    }

    // Batched builds: every BLAS in one vkCmdBuildAccelerationStructuresKHR call against one call
    // each, into structures of their own (the traced ones may be compacted), each with its own
    // scratch region so neither variant needs barriers between builds.
    if (time_blas && blases.size() > 1) {
        std::vector<vk::AccelerationStructure> targets;
        targets.reserve(blases.size());
        std::vector<VkDeviceSize> offsets;
        VkDeviceSize total = 0;
        const VkDeviceSize alignment = std::max<VkDeviceSize>(caps.min_scratch_offset_alignment, 1);
        for (const auto& db : blases) {
            targets.emplace_back(dev, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                                 db.sizes.acceleration_structure);
            offsets.push_back(total);
            total += vk::align_up(std::max<VkDeviceSize>(db.sizes.build_scratch, 1), alignment);
        }
        std::vector<const vk::BuildInputs*> inputs;
        std::vector<vk::AccelerationStructure*> dsts;
        for (size_t i = 0; i < blases.size(); ++i) {
            inputs.push_back(&blases[i].inputs);
            dsts.push_back(&targets[i]);
        }
        auto run_builds = [&](bool batched) {
            VkDeviceAddress base = ds.scratch.reserve(total);
            std::vector<VkDeviceAddress> scratch;
            for (auto o : offsets) scratch.push_back(base + o);
            vk::Timestamps ts(dev, 1);
            auto start = Clock::now();
            VkCommandBuffer cmd = ds.commands.begin();
            ts.reset(cmd);
            vk::cmd_build_barrier(dev, cmd);
            uint32_t t = ts.begin(cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR);
            if (batched) {
                vk::cmd_build_batch(dev, cmd, inputs, dsts, scratch);
            } else {
                for (size_t i = 0; i < inputs.size(); ++i)
                    vk::cmd_build(dev, cmd, *inputs[i], VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                  nullptr, *dsts[i], scratch[i]);
            }
            ts.end(cmd, t, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR);
            ds.commands.submit_and_wait("vkQueueSubmit (batched acceleration structure builds)");
            return measure::Sample{ts.seconds().at(0), since(start)};
        };
        auto batched = measure_metric("blas_build_batched", [&] { return run_builds(true); });
        auto each = measure_metric("blas_build_one_call_each", [&] { return run_builds(false); });
        device_seconds += batched.time_spent + each.time_spent;
        if (batched.median > 0) r.metrics["batched_build_speedup"] = each.median / batched.median;
        r.timings["blas_build_batched"] = std::move(batched);
        r.timings["blas_build_one_call_each"] = std::move(each);
    }

    // TLAS.
    std::vector<scene::Instance> device_instances = s.tlas.instances;
    if (options.corrupt_device_instance_transform && !device_instances.empty())
        device_instances[0].transform[3] += 1.0f;
    auto addresses = blas_addresses(blases);
    auto tlas_inputs =
        vk::make_tlas_inputs(dev, ds.commands, device_instances, addresses, s.tlas.build_flags);
    auto tlas_sizes = vk::query_build_sizes(dev, tlas_inputs);
    vk::AccelerationStructure tlas(dev, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR,
                                   tlas_sizes.acceleration_structure);
    auto tlas_rec = build_record("tlas", "build", tlas_inputs, tlas_sizes);
    tlas_rec.device_seconds = timed_build(ds, tlas_inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                          nullptr, tlas, tlas_sizes.build_scratch);
    device_seconds += *tlas_rec.device_seconds;
    ++ledger.structures_built;
    r.builds.push_back(tlas_rec);
    if (time_tlas) {
        auto stats = measure_metric("tlas_build", [&] {
            double cpu = 0;
            double gpu = timed_build(ds, tlas_inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr,
                                     tlas, tlas_sizes.build_scratch, &cpu);
            return measure::Sample{gpu, cpu};
        });
        device_seconds += stats.time_spent;
        if (stats.median > 0)
            r.metrics["tlas_build_instances_per_second"] =
                static_cast<double>(tlas_inputs.primitive_count) / stats.median;
        r.timings["tlas_build"] = std::move(stats);
    }

    // Pipelines, one per distinct pipeline-flag set among the batches.
    auto needs = probes::probe_needs(c, s.has_aabbs, features.maintenance1);
    auto shaders = probes::shader_set(needs);
    std::vector<vk::HitGroupShaders> groups;
    for (const auto& h : s.sbt.hit_groups) {
        vk::HitGroupShaders g;
        g.procedural = h.intersection && needs.intersection;
        g.intersection = g.procedural;
        g.closest_hit = h.closest_hit;
        g.any_hit = h.any_hit;
        g.any_hit_action = probes::any_hit_action_code(h.any_hit_action);
        groups.push_back(g);
    }
    // The session owns the pipelines; an earlier case's is bound when its key matches.
    std::map<uint32_t, const vk::RayTracingPipeline*> pipelines;  // this case's, by flags
    auto pipeline_for = [&](uint32_t flags) -> const vk::RayTracingPipeline& {
        auto it = pipelines.find(flags);
        if (it != pipelines.end()) return *it->second;
        vk::PipelineDescription d;
        d.hit_groups = groups;
        d.miss_shaders = s.sbt.miss_shaders;
        d.flags = flags;
        d.bindings = {needs.builtins, needs.log, needs.intersection};
        const auto& shared =
            session_pipeline(ds.ray_tracing_pipelines, ray_tracing_pipeline_key(shaders, d), ledger, [&] {
                d.raygen = &ds.spirv.module(dev, shaders.raygen);
                d.miss = &ds.spirv.module(dev, shaders.miss);
                d.closest_hit = &ds.spirv.module(dev, shaders.closest_hit);
                if (shaders.any_hit) d.any_hit = &ds.spirv.module(dev, *shaders.any_hit);
                if (shaders.intersection) d.intersection = &ds.spirv.module(dev, *shaders.intersection);
                return std::make_unique<vk::RayTracingPipeline>(dev, ds.commands, d,
                                                                ds.pipeline_cache.handle());
            });
        return *pipelines.emplace(flags, &shared).first->second;
    };
    for (const auto& item : coverage_items(c, needs, s.has_aabbs)) r.facts["covers:" + item] = "yes";
    std::vector<model::Api> apis = c.check.apis;
    if (contains(apis, model::Api::ray_query) && !features.ray_query) {
        std::erase(apis, model::Api::ray_query);
        r.facts["skipped:ray_query"] = "device lacks ray query; the pipeline part ran";
        ledger.skipped.push_back("ray query: the device lacks it");
    }
    const vk::ComputePipeline* query_pipeline_of_case = nullptr;
    auto query_pipeline = [&]() -> const vk::ComputePipeline& {
        if (query_pipeline_of_case) return *query_pipeline_of_case;
        const std::string module_name = needs.log ? "probe.comp.log" : "probe.comp";
        const auto bindings = probes::ray_query_bindings(needs);
        query_pipeline_of_case = &session_pipeline(
            ds.compute_pipelines,
            compute_pipeline_key(module_name, bindings, probes::ray_query_push_constant_bytes), ledger, [&] {
                return std::make_unique<vk::ComputePipeline>(dev, ds.spirv.module(dev, module_name), bindings,
                                                             probes::ray_query_push_constant_bytes,
                                                             ds.pipeline_cache.handle());
            });
        return *query_pipeline_of_case;
    };
    if (!contains(c.check.apis, model::Api::pipeline))
        ledger.skipped.push_back("ray-tracing pipeline: not asked for");
    if (!needs.intersection) ledger.skipped.push_back("intersection shader: no AABB geometry reached");
    if (!needs.any_hit) ledger.skipped.push_back("any-hit shader: no hit group asks for one");
    if (!needs.builtins) ledger.skipped.push_back("built-in probes: not asked for");

    ReferenceCache reference_cache(
        options.cache_dir.empty() ? std::filesystem::path() : options.cache_dir / "reference", ledger);
    reference::TraceOptions trace_options;
    trace_options.tolerances = c.check.tolerances;
    if (options.strict) trace_options.tolerances.strict = true;
    trace_options.sample = c.check.reference_sample;
    compare::CompareOptions compare_options;
    compare_options.max_mismatching_rays = options.max_mismatches;
    if (options.strict) compare_options.strict = true;

    MissCount misses;
    // Traces every batch against the current TLAS and compares with the reference of `state`.
    auto trace_and_compare = [&](const reference::SceneState& state, const std::string& suffix, bool timed) {
        std::unique_ptr<vk::Buffer> aabb_table;
        if (needs.intersection) {
            auto words = probes::aabb_table_words(state.blas_states, *state.instances);
            aabb_table = std::make_unique<vk::Buffer>(vk::make_buffer_with(
                dev, ds.commands, std::as_bytes(std::span(words)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
        }
        std::unique_ptr<vk::Buffer> query_table, query_groups;
        const bool ray_query = contains(apis, model::Api::ray_query);
        if (ray_query) {
            auto words = probes::aabb_table_words(state.blas_states, *state.instances);
            query_table = std::make_unique<vk::Buffer>(vk::make_buffer_with(
                dev, ds.commands, std::as_bytes(std::span(words)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
            auto groups_words = probes::ray_query_hit_group_words(s.sbt.hit_groups);
            query_groups = std::make_unique<vk::Buffer>(
                vk::make_buffer_with(dev, ds.commands, std::as_bytes(std::span(groups_words)),
                                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
        }
        for (const auto& batch : s.batches) {
            std::optional<reference::ExpectedBatch> batch_expected;
            for (auto api : apis) {
                const bool query = api == model::Api::ray_query;
                if (query && batch.pipeline_flags != 0) {
                    ledger.skipped.push_back("ray query of batch " + batch.name +
                                             ": pipeline skip flags have no ray-query equivalent");
                    continue;
                }
                std::unique_ptr<probes::BatchTracer> tracer_holder;
                const void* pipeline = nullptr;
                if (query) {
                    const vk::ComputePipeline& bound = query_pipeline();
                    pipeline = &bound;
                    tracer_holder = std::make_unique<probes::BatchTracer>(
                        dev, ds.commands, bound, batch, needs, *query_table, *query_groups,
                        static_cast<uint32_t>(s.sbt.hit_groups.size()));
                } else {
                    const vk::RayTracingPipeline& bound = pipeline_for(batch.pipeline_flags);
                    pipeline = &bound;
                    tracer_holder = std::make_unique<probes::BatchTracer>(dev, ds.commands, bound, batch,
                                                                          needs, aabb_table.get());
                }
                auto& tracer = *tracer_holder;
                const std::string api_suffix = query ? " [ray_query]" : "";
                if (!batch.rays.empty() && ds.dispatched_pipelines.insert(pipeline).second) {
                    // A pipeline's first dispatch is one ray, its time counted as creating the
                    // pipeline (where a driver compiles at first dispatch, as lavapipe does), so
                    // that the batch's trace is the device tracing and nothing else.
                    ledger.pipeline_seconds += tracer.trace(tlas.handle(), 1).cpu_seconds;
                }
                auto timing = tracer.trace(tlas.handle());
                device_seconds += timing.device_seconds;
                auto records = tracer.read_back();
                const std::string name = batch.name + api_suffix;
                // The device's time for this batch: the median when the trace is timed, else the
                // one trace.
                double trace_seconds = timing.device_seconds;
                if (timed && time_trace) {
                    auto stats = measure_metric("trace:" + name, [&] {
                        auto t = tracer.trace(tlas.handle());
                        return measure::Sample{t.device_seconds, t.cpu_seconds};
                    });
                    device_seconds += stats.time_spent;
                    if (stats.median > 0) {
                        trace_seconds = stats.median;
                        r.metrics["trace_rays_per_second:" + name] =
                            static_cast<double>(batch.rays.size()) / stats.median;
                    }
                    r.timings["trace:" + name] = std::move(stats);
                } else if (timed) {
                    auto single = measure::summarize({timing.device_seconds});
                    single.cpu_wall_median = timing.cpu_seconds;
                    r.timings["trace:" + name] = std::move(single);
                }
                ledger.queries_issued += tracer.timestamps_issued();
                ledger.queries_by_type["timestamp"] += tracer.timestamps_issued();
                // One reference result per batch and state serves every API.
                const uint64_t computed_before = ledger.reference_computed;
                if (!batch_expected) batch_expected = reference_cache.get(state, batch, trace_options);
                const auto& expected = *batch_expected;
                // The reference's cost (BVH build and trace) beside the device's trace of the same
                // batch, per checked ray: the reference must never dominate a run. Timed (check.timed
                // "reference"), it is repeated like a device timing, never from the cache: each
                // repetition builds the BVH and traces the batch; else it is the one computation of
                // this run, if any.
                const double checked = static_cast<double>(expected.rays.size());
                const double device_seconds_per_ray =
                    batch.rays.empty() ? 0.0 : trace_seconds / static_cast<double>(batch.rays.size());
                std::optional<double> reference_seconds;
                if (ledger.reference_computed != computed_before)
                    reference_seconds = reference_cache.last_compute_seconds();
                if (timed && time_reference && !query) {
                    // Like the device's, the repetitions build and trace into storage they own: the
                    // first allocates the BVH and the result, the others reuse them (fresh memory
                    // costs page faults, which the device's timings do not include either).
                    std::unique_ptr<reference::ReferenceScene> timed_scene;
                    reference::ExpectedBatch traced;
                    std::vector<double> build_parts, trace_parts;  // of the repetitions that reused
                    auto stats = measure_metric("reference:" + batch.name + suffix, [&] {
                        const auto start = Clock::now();
                        const bool reused = timed_scene != nullptr;
                        if (reused)
                            timed_scene->rebuild(state);
                        else
                            timed_scene = std::make_unique<reference::ReferenceScene>(state);
                        const double built = since(start);
                        timed_scene->trace(batch, trace_options, traced);
                        const double seconds = since(start);
                        if (reused) build_parts.push_back(built), trace_parts.push_back(seconds - built);
                        return measure::Sample{seconds, seconds};
                    });
                    if (stats.median > 0) reference_seconds = stats.median;
                    r.timings["reference:" + batch.name + suffix] = std::move(stats);
                    // The split, by the medians of its parts: the trace against the device's trace,
                    // and the BVH build (which every batch of the same state shares).
                    if (!trace_parts.empty() && checked > 0) {
                        const double build_median = measure::median_of(build_parts);
                        const double trace_median = measure::median_of(trace_parts);
                        r.metrics["reference_bvh_build_seconds:" + batch.name + suffix] = build_median;
                        if (device_seconds_per_ray > 0 && trace_median > 0)
                            r.metrics["reference_trace_over_trace_seconds:" + name + suffix] =
                                (trace_median / checked) / device_seconds_per_ray;
                    }
                }
                if (reference_seconds && *reference_seconds > 0 && checked > 0) {
                    r.metrics["reference_rays_per_second:" + batch.name + suffix] =
                        checked / *reference_seconds;
                    if (device_seconds_per_ray > 0)
                        r.metrics["reference_over_trace_seconds:" + name + suffix] =
                            (*reference_seconds / checked) / device_seconds_per_ray;
                }
                for (const auto& ray : expected.rays) {
                    if (ray.candidate_count == 0 || ray.undefined) continue;
                    ++misses.rays_with_candidates;
                    if (ray.ray < records.hits.size() &&
                        records.hits[ray.ray].outcome == probes::outcome_miss)
                        ++misses.missed;
                }
                auto verdict = compare::compare_batch(expected, batch, records, compare_options);
                verdict.batch = name + suffix;
                r.batches.push_back(std::move(verdict));
            }
        }
    };

    auto state = reference::initial_state(s);
    trace_and_compare(state, "", true);

    // BLAS updates (MODE_UPDATE), each against a full rebuild of the same data into a structure
    // kept across steps (so neither side pays for fresh memory); every step is traced. With
    // "update" in check.timed both are repeated adaptively, else each is measured once after a
    // warm-up of the same operation.
    const bool time_update = contains(c.check.timed, model::Metric::update);
    for (size_t i = 0; i < s.blases.size(); ++i) {
        const auto& sb = s.blases[i];
        auto& db = blases[i];
        std::unique_ptr<vk::AccelerationStructure> rebuilt;
        for (size_t k = 0; k < sb.updates.size(); ++k) {
            const std::string step = sb.name + "#" + std::to_string(k + 1);
            auto inputs = vk::make_blas_inputs(dev, ds.commands, sb.updates[k], sb.build_flags);
            auto sizes = vk::query_build_sizes(dev, inputs);
            auto urec = build_record(sb.name, "update", inputs, sizes);
            urec.device_seconds = timed_build(ds, inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR,
                                              db.structure.get(), *db.structure, sizes.update_scratch);
            if (!rebuilt)
                rebuilt = std::make_unique<vk::AccelerationStructure>(
                    dev, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, sizes.acceleration_structure);
            auto update_once = [&] {
                double cpu = 0;
                double gpu = timed_build(ds, inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR,
                                         db.structure.get(), *db.structure, sizes.update_scratch, &cpu);
                return measure::Sample{gpu, cpu};
            };
            auto rebuild_once = [&] {
                double cpu = 0;
                double gpu = timed_build(ds, inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr,
                                         *rebuilt, sizes.build_scratch, &cpu);
                return measure::Sample{gpu, cpu};
            };
            double update_seconds = 0, rebuild_seconds = 0;
            if (time_update) {
                auto u = measure_metric("update:" + step, update_once);
                auto b2 = measure_metric("rebuild:" + step, rebuild_once);
                update_seconds = u.median;
                rebuild_seconds = b2.median;
                device_seconds += u.time_spent + b2.time_spent;
                r.timings["update:" + step] = std::move(u);
                r.timings["rebuild:" + step] = std::move(b2);
            } else {
                rebuild_once();  // warm-up: the update above already warmed its side
                update_seconds = update_once().device_seconds;
                rebuild_seconds = rebuild_once().device_seconds;
                device_seconds += update_seconds + 2 * rebuild_seconds;
            }
            device_seconds += *urec.device_seconds;
            if (rebuild_seconds > 0)
                r.metrics["update_over_rebuild:" + step] = update_seconds / rebuild_seconds;
            r.builds.push_back(urec);
            db.inputs = std::move(inputs);
            // The TLAS refers to the BLAS by address, which an in-place update keeps; rebuild it
            // so its bounds cover the moved geometry.
            timed_build(ds, tlas_inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, tlas,
                        tlas_sizes.build_scratch);
            state.blas_states[i] = &sb.updates[k];
            trace_and_compare(state, "@" + sb.name + "#update" + std::to_string(k + 1), false);
        }
    }

    // TLAS frames: new instance transforms as an update or a rebuild.
    for (size_t f = 0; f < s.tlas.frames.size(); ++f) {
        vk::update_tlas_instances(dev, ds.commands, tlas_inputs, s.tlas.frames[f], addresses);
        bool as_update = s.tlas.frames_as_update;
        auto frec = build_record("tlas", as_update ? "update" : "build", tlas_inputs, tlas_sizes);
        frec.device_seconds = timed_build(ds, tlas_inputs,
                                          as_update ? VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR
                                                    : VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                          as_update ? &tlas : nullptr, tlas,
                                          as_update ? tlas_sizes.update_scratch : tlas_sizes.build_scratch);
        device_seconds += *frec.device_seconds;
        r.builds.push_back(frec);
        state.instances = &s.tlas.frames[f];
        trace_and_compare(state, "@frame" + std::to_string(f + 1), false);
    }

    if (c.stress) emit_stress_metrics(*c.stress, misses, r);

    ledger.shaders_compiled = ds.spirv.modules_created() - modules_before;
    ledger.bytes_allocated = dev.bytes_allocated.load() - bytes_before;
    r.validation_messages = pool.instance().validation_messages().drain();

    uint64_t failures = 0, warnings = 0;
    std::string first;
    for (const auto& b : r.batches) {
        failures += b.failures;
        warnings += b.warnings;
        if (first.empty() && !b.first_mismatches.empty()) {
            const auto& m = b.first_mismatches.front();
            if (m.severity == compare::Severity::failure)
                first = b.batch + " ray " + std::to_string(m.ray) + " " + m.stage + "." + m.field + " (" +
                        m.rule + "): expected " + m.expected + ", observed " + m.observed;
        }
    }
    if (!r.validation_messages.empty()) {
        r.verdict = Verdict::failed;
        r.reason += std::to_string(r.validation_messages.size()) +
                    " validation message(s): " + r.validation_messages[0];
    } else if (failures > 0 || !r.reason.empty()) {
        r.verdict = Verdict::failed;
        r.reason += std::to_string(failures) + " mismatch(es); first: " + first;
    } else {
        r.verdict = Verdict::passed;
        if (warnings > 0) r.reason = std::to_string(warnings) + " quality warning(s)";
    }
    r.device_seconds = device_seconds;
    r.wall_seconds = since(wall_start);
    r.harness_overhead_seconds = std::max(0.0, r.wall_seconds - device_seconds);
    return r;
}

}  // namespace asb::runner
