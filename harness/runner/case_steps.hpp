// The steps of a case, in the order run_case takes them. Each is a function of the case context
// and what earlier steps made:
//   build_blases        BLASes, with compaction and serialization (timed where asked)
//   time_batched_builds every BLAS in one call against one call each (cases of several BLASes)
//   build_tlas          the TLAS over the (final) BLASes
//   run_query_readback  the queries check.query_readback names, read back every way (step_queries.cpp)
//   CaseTracer          pipelines and reference per batch; trace_and_compare of one scene state
//   run_tlas_copies     TLAS compaction, clone and serialization round trip, each copy traced
//   run_blas_updates    MODE_UPDATE steps against rebuilds, each traced
//   run_tlas_frames     new instance definitions, each traced
//   conclude            the verdict from the batches, stress metrics, the ledger's totals
// Adding a build mode means editing one step.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compare/compare.hpp"
#include "probes/shader_variants.hpp"
#include "probes/tracer.hpp"
#include "reference/reference.hpp"
#include "runner/case_context.hpp"
#include "runner/reference_cache.hpp"

namespace asb::runner {

// One BLAS on the device: its inputs for the current state and the structure traced.
struct DeviceBlas {
    vk::BuildInputs inputs;
    vk::BuildSizes sizes;
    std::shared_ptr<vk::AccelerationStructure> structure;
    // The structure the build made (or its compacted copy) while a deserialized copy stands in its
    // place, kept for the BLAS's updates: an update's source must have been built with
    // ALLOW_UPDATE (VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03667); a deserialized copy
    // was made by a copy, not by that build.
    std::shared_ptr<vk::AccelerationStructure> update_source;
};

struct DeviceTlas {
    std::vector<VkDeviceAddress> blas_addresses;  // of scene BLAS i
    vk::BuildInputs inputs;
    vk::BuildSizes sizes;
    vk::AccelerationStructure structure;
};

// The timer of a copy sequence: each operation timed as "<operation>:<structure>" when the case
// times `metric`, else run once (and counted).
vk::OperationTimer copy_timer(CaseContext& ctx, model::Metric metric, const std::string& structure);
// The type a structure is created with: its level, or GENERIC where the case asks.
VkAccelerationStructureTypeKHR creation_type(const model::StructureOps& ops, VkAccelerationStructureTypeKHR level);

// The record of one structure operation: its inputs' counts and flags, and the queried sizes.
result::BuildRecord build_record(const std::string& structure, const char* operation, const vk::BuildInputs& inputs,
                                 const vk::BuildSizes& sizes);

std::vector<DeviceBlas> build_blases(CaseContext& ctx);
void time_batched_builds(CaseContext& ctx, const std::vector<DeviceBlas>& blases);
DeviceTlas build_tlas(CaseContext& ctx, const std::vector<DeviceBlas>& blases);
// Each query of check.query_readback on the structures the build made, read through
// vkGetQueryPoolResults and vkCmdCopyQueryPoolResults in every mode and judged (R7.11).
void run_query_readback(CaseContext& ctx, const std::vector<DeviceBlas>& blases, const DeviceTlas& tlas);

// Rays whose reference has any candidate (certain or ambiguous), and how many of those missed.
struct MissCount {
    uint64_t rays_with_candidates = 0;
    uint64_t missed = 0;
};

// A stress case's error statistics and violation counts over its batches (r.batches), as metrics
// "stress:<series>/<what>:<x>" that the report plots against x (conclude() calls it): over the
// pipeline's batches (the figures baselines hold; every batch when the case traced no pipeline),
// and where the case traced more than one API, per API as "stress:<series>/<what>@<api>:<x>"
// (side by side in the report).
void emit_stress_metrics(const model::StressPoint& point, const MissCount& misses, result::CaseResult& r);

// Traces every batch through every API the case checks, and compares with the reference.
class CaseTracer {
  public:
    CaseTracer(CaseContext& ctx, const DeviceTlas& tlas);
    // Traces every batch against the current TLAS and compares with the reference of `state`;
    // `suffix` names the state in batch names ("" first, "@blas#update1", "@frame2"); `timed`:
    // the trace and reference metrics the case times are measured here.
    void trace_and_compare(const reference::SceneState& state, const std::string& suffix, bool timed);
    const MissCount& misses() const { return misses_; }

  private:
    struct Pipelines;
    const vk::RayTracingPipeline& pipeline_for(uint32_t flags);
    // The pipeline of the ray-query probe in `api`'s stage, shared through the device session.
    probes::QueryProgram query_program(model::Api api);
    bool closest_hit_trigger(model::Api api);  // builds the trigger structure on first use
    void trace_batch(const reference::SceneState& state, const scene::RayBatch& batch, model::Api api,
                     const std::string& suffix, bool timed, std::optional<reference::ExpectedBatch>& expected);
    void time_reference(const reference::SceneState& state, const scene::RayBatch& batch,
                        const std::string& suffix, const std::string& name, double checked,
                        double device_seconds_per_ray, std::optional<double>& reference_seconds);

    CaseContext& ctx_;
    const DeviceTlas& tlas_;
    probes::ProbeNeeds needs_;
    probes::ShaderSet shaders_;
    std::vector<vk::HitGroupShaders> groups_;
    std::vector<model::Api> apis_;
    std::map<uint32_t, const vk::RayTracingPipeline*> pipelines_;  // this case's, by pipeline flags
    std::unique_ptr<probes::TriggerStructure> trigger_;  // the closest-hit ray-query stage's
    std::unique_ptr<vk::Buffer> aabb_table_, query_table_, query_groups_;
    ReferenceCache reference_cache_;
    reference::TraceOptions trace_options_;
    compare::CompareOptions compare_options_;
    // The expected fetched positions of the state being traced (check.probes "positions").
    std::optional<reference::ExpectedPositions> positions_;
    MissCount misses_;
};

// The TLAS's copies (compaction, clone, serialization over deserialized BLASes), each traced and
// compared with the reference of `state` in place of the original, which is kept and restored.
void run_tlas_copies(CaseContext& ctx, const std::vector<DeviceBlas>& blases, DeviceTlas& tlas, CaseTracer& tracer,
                     const reference::SceneState& state);

void run_blas_updates(CaseContext& ctx, std::vector<DeviceBlas>& blases, DeviceTlas& tlas, CaseTracer& tracer,
                      reference::SceneState& state);
void run_tlas_frames(CaseContext& ctx, DeviceTlas& tlas, CaseTracer& tracer, reference::SceneState& state);

// The verdict and totals, once every step has run.
void conclude(CaseContext& ctx, const MissCount& misses);

}  // namespace asb::runner
