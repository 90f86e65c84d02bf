// The device side of the probes: loads the SPIR-V modules a case needs, binds the record
// buffers and traces one ray batch, reading back exactly what the probes wrote.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "probes/query_stages.hpp"
#include "probes/record.hpp"
#include "probes/shader_variants.hpp"
#include "scene/scene.hpp"
#include "vulkan/pipeline.hpp"
#include "vulkan/pipeline_graphics.hpp"
#include "vulkan/repeated.hpp"

namespace asb::probes {

// SPIR-V modules by variant name, created once per device and counted for the ledger.
class SpirvLibrary {
  public:
    explicit SpirvLibrary(std::filesystem::path dir) : dir_(std::move(dir)) {}
    const vk::ShaderModule& module(vk::Device& device, const std::string& name);
    uint64_t modules_created() const { return created_; }
    const std::filesystem::path& dir() const { return dir_; }

  private:
    std::filesystem::path dir_;
    std::map<std::string, std::unique_ptr<vk::ShaderModule>> modules_;
    uint64_t created_ = 0;
};

// The AABB table the intersection probe reads (binding 5), from the traced BLAS states and
// instances; see shaders/probe.rint.
std::vector<uint32_t> aabb_table_words(const std::vector<const scene::BlasState*>& blas_states,
                                       const std::vector<scene::Instance>& instances);

// The ray-query probe's hit-group table: bit 0 closest-hit present, bit 1 any-hit present,
// bits 8.. the any-hit action (0 accept, 1 ignore, 2 terminate, 3 ignore even primitives).
std::vector<uint32_t> ray_query_hit_group_words(const std::vector<model::HitGroup>& groups);
uint32_t any_hit_action_code(model::AnyHitAction action);

// The ray-query probe's workgroup width (local_size_x in shaders/probe.comp).
inline constexpr uint32_t ray_query_group_size = 64;

// The pipeline that runs the ray-query probe of one stage (query_stages.hpp): compute, graphics
// (vertex, fragment) or ray tracing (raygen; closest-hit with the trigger structure).
struct QueryProgram {
    model::Api api = model::Api::ray_query;
    const vk::ComputePipeline* compute = nullptr;
    const vk::GraphicsPipeline* graphics = nullptr;
    const vk::RayTracingPipeline* ray_tracing = nullptr;
    VkAccelerationStructureKHR trigger = VK_NULL_HANDLE;  // closest-hit: binding 7
    const vk::DescriptorSet& descriptors() const;
};

// The ray buffer (binding 1): the rays (scene::Ray), then, for a batch with per-ray arguments,
// five words a ray (scene::RayArguments: flags, cull mask, SBT offset, SBT stride, miss index),
// which probe.rgen traces with in place of the push constants.
std::vector<std::byte> ray_buffer_bytes(const scene::RayBatch& batch);
// The ray-tracing probe's push constants: flags, cull mask, SBT offset and stride, miss index,
// ray count and the word where per-ray arguments start, 0 without (shaders/probe.rgen).
inline constexpr uint32_t pipeline_push_constant_bytes = 7 * sizeof(uint32_t);

// Everything bound for one batch: rays in, records out.
class BatchTracer {
  public:
    BatchTracer(vk::Device& device, vk::Commands& commands, const vk::RayTracingPipeline& pipeline,
                const scene::RayBatch& batch, const ProbeNeeds& needs, const vk::Buffer* aabb_table);
    // The ray-query probe of any stage (shaders/ray_query_loop.glsl): the AABB table is always
    // bound, and `hit_groups` holds one word per hit group (see ray_query_hit_group_words).
    BatchTracer(vk::Device& device, vk::Commands& commands, const QueryProgram& program,
                const scene::RayBatch& batch, const ProbeNeeds& needs, const vk::Buffer& aabb_table,
                const vk::Buffer& hit_groups, uint32_t hit_group_count);

    // Clears the records, traces the batch once against `tlas` (only its first `ray_limit` rays,
    // in a launch of that width, when it has more), waits; returns the device seconds of the
    // trace (GPU timestamps) and the CPU wall seconds of the submission.
    struct Timing {
        double device_seconds = 0;
        double cpu_seconds = 0;
    };
    Timing trace(VkAccelerationStructureKHR tlas, uint32_t ray_limit = UINT32_MAX);
    // For timing: `repetitions` traces of the whole batch in one submission (the hit records are
    // not cleared between them; the invocation logs are), and the plain loop of the same traces.
    vk::RepetitionTimes repeat(VkAccelerationStructureKHR tlas, uint32_t repetitions);
    double plain_loop(VkAccelerationStructureKHR tlas, uint32_t repetitions);
    BatchRecords read_back();
    uint64_t timestamps_issued() const { return timestamps_issued_; }

  private:
    struct Launch {
        uint32_t width = 0, height = 1, depth = 1;
    };
    void bind_records(const vk::Buffer* aabb_table);
    // The parameters of an indirect launch (the batch's launch command) into indirect_.
    void write_indirect(const Launch& launch);
    // The batch's trace command over `launch`.
    void trace_rays(VkCommandBuffer cmd, const Launch& launch) const;
    // One trace as a repeatable command (vulkan/repeated.hpp).
    vk::RepeatedCommand command(VkAccelerationStructureKHR tlas, uint32_t ray_limit, bool clear_records);
    // Records the ray-query probe's work for `rays` rays (tracer_query.cpp).
    void record_query(VkCommandBuffer cmd, const uint32_t (&push)[8], uint32_t rays, const Launch& launch) const;

    vk::Device& device_;
    vk::Commands& commands_;
    const vk::RayTracingPipeline* pipeline_ = nullptr;
    std::optional<QueryProgram> query_;
    std::unique_ptr<vk::Framebuffer> framebuffer_;  // the fragment stage's
    uint32_t hit_group_count_ = 0;
    const scene::RayBatch& batch_;
    ProbeNeeds needs_;
    vk::Buffer rays_, hits_, builtins_, logs_, positions_;
    vk::Buffer indirect_;  // VkTraceRaysIndirectCommand(2)KHR of the launch being recorded
    const vk::Buffer* aabb_table_;
    uint64_t timestamps_issued_ = 0;
    std::vector<std::pair<uint32_t, const vk::Buffer*>> bindings_;
};

}  // namespace asb::probes
