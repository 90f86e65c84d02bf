// The device side of the probes: loads the SPIR-V modules a case needs, binds the record
// buffers and traces one ray batch, reading back exactly what the probes wrote.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "probes/record.hpp"
#include "probes/shader_variants.hpp"
#include "scene/scene.hpp"
#include "vulkan/pipeline.hpp"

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

// Everything bound for one batch: rays in, records out.
class BatchTracer {
  public:
    BatchTracer(vk::Device& device, vk::Commands& commands, const vk::RayTracingPipeline& pipeline,
                const scene::RayBatch& batch, const ProbeNeeds& needs, const vk::Buffer* aabb_table);

    // Clears the records, traces the batch once against `tlas`, waits; returns the device
    // seconds of the trace (GPU timestamps) and the CPU wall seconds of the submission.
    struct Timing {
        double device_seconds = 0;
        double cpu_seconds = 0;
    };
    Timing trace(VkAccelerationStructureKHR tlas);
    BatchRecords read_back();
    uint64_t timestamps_issued() const { return timestamps_.issued(); }

  private:
    vk::Device& device_;
    vk::Commands& commands_;
    const vk::RayTracingPipeline& pipeline_;
    const scene::RayBatch& batch_;
    ProbeNeeds needs_;
    vk::Buffer rays_, hits_, builtins_, logs_;
    const vk::Buffer* aabb_table_;
    vk::Timestamps timestamps_;
    std::vector<std::pair<uint32_t, const vk::Buffer*>> bindings_;
};

}  // namespace asb::probes
