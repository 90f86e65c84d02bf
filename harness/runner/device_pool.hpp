// The process's device context: one Vulkan instance, the chosen physical device, and one
// logical device per distinct feature set that cases ask for (created on first use), each
// with its command pool, scratch buffer, pipeline cache, SPIR-V modules, BLAS cache and the
// pipelines cases have created.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "probes/tracer.hpp"
#include "result/run_result.hpp"
#include "vulkan/acceleration.hpp"
#include "vulkan/context.hpp"
#include "vulkan/pipeline.hpp"

namespace asb::runner {

class DeviceSession {
  public:
    DeviceSession(const vk::Instance& instance, const vk::Instance::PhysicalDevice& physical,
                  const vk::DeviceFeatures& features, const std::filesystem::path& cache_dir,
                  const std::filesystem::path& spirv_dir);

    vk::Device device;
    vk::Commands commands;
    vk::Scratch scratch;
    vk::PipelineCache pipeline_cache;
    probes::SpirvLibrary spirv;
    // BLASes built from identical inputs (content hash) in this run, for cases that do not
    // measure the build.
    std::map<io::Digest, std::shared_ptr<vk::AccelerationStructure>> blas_by_content;
    // Pipelines by canonical key (ray_tracing_pipeline_key, compute_pipeline_key), created by the
    // first case that needs one and bound by later ones. Sharing is safe because every trace
    // rewrites the pipeline's descriptor set before it records (probes::BatchTracer::trace) and
    // waits for its submission; the shader binding table is fixed by the key.
    std::map<std::string, std::unique_ptr<vk::RayTracingPipeline>> ray_tracing_pipelines;
    std::map<std::string, std::unique_ptr<vk::ComputePipeline>> compute_pipelines;
    std::map<std::string, std::unique_ptr<vk::GraphicsPipeline>> graphics_pipelines;
    // The pipelines above that have been dispatched once (a driver may compile a pipeline's
    // shaders at its first dispatch rather than at its creation: lavapipe does).
    std::set<const void*> dispatched_pipelines;
};

// What identifies a ray-tracing pipeline: the probe variants by name (which, within one
// session, fix the modules `description` points at) and every other field of `description`.
std::string ray_tracing_pipeline_key(const probes::ShaderSet& shaders,
                                     const vk::PipelineDescription& description);

// What identifies a compute pipeline: its module's variant name, its bindings and push constants.
std::string compute_pipeline_key(const std::string& module_name,
                                 const std::vector<VkDescriptorSetLayoutBinding>& bindings,
                                 uint32_t push_constant_bytes);

// The pipeline-cache file of one logical device: by device, driver and UUID, and by the enabled
// feature set (each set is its own VkDevice and VkPipelineCache; one file for all of them would
// keep only the last session's pipelines).
std::string pipeline_cache_file_name(const vk::Capabilities& caps, const vk::DeviceFeatures& features);

class DevicePool {
  public:
    // `selector`: an index or a name substring; empty picks lavapipe when present, else the first
    // device with ray tracing. Throws std::runtime_error when none matches.
    DevicePool(bool validation, const std::string& selector, std::filesystem::path cache_dir,
               std::filesystem::path spirv_dir);

    vk::Instance& instance() { return instance_; }
    const vk::Instance::PhysicalDevice& physical() const { return *physical_; }
    DeviceSession& session(const vk::DeviceFeatures& features);
    const std::filesystem::path& cache_dir() const { return cache_dir_; }

  private:
    vk::Instance instance_;
    const vk::Instance::PhysicalDevice* physical_ = nullptr;
    std::filesystem::path cache_dir_, spirv_dir_;
    std::map<vk::DeviceFeatures, std::unique_ptr<DeviceSession>> sessions_;
};

// A file-name-safe key of a device and driver: "<device>-<driver-version>".
std::string baseline_key(const vk::Capabilities& caps);

// The device and driver as results and baselines name them.
result::DeviceIdentity identity_of(const vk::Capabilities& caps);

}  // namespace asb::runner
