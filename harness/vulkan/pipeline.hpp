// Ray-tracing pipelines: shader modules, the descriptor layout the probes use, the pipeline
// with its shader groups, the shader binding table, and an on-disk pipeline cache.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "vulkan/resources.hpp"

namespace asb::vk {

// VkPipelineCreationFeedback (core in Vulkan 1.3), for a pipeline's pNext where the device has
// 1.3: whether the driver found the pipeline in the cache. Not copied: info points at feedback.
struct CreationFeedback {
    VkPipelineCreationFeedback feedback{};
    VkPipelineCreationFeedbackCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CREATION_FEEDBACK_CREATE_INFO};

    CreationFeedback() { info.pPipelineCreationFeedback = &feedback; }
    CreationFeedback(const CreationFeedback&) = delete;
    CreationFeedback& operator=(const CreationFeedback&) = delete;

    const void* next(const Device& device) const {
        return device.caps().api_version_number >= VK_API_VERSION_1_3 ? &info : nullptr;
    }
    bool cache_hit() const {
        return (feedback.flags & VK_PIPELINE_CREATION_FEEDBACK_VALID_BIT) &&
               (feedback.flags & VK_PIPELINE_CREATION_FEEDBACK_APPLICATION_PIPELINE_CACHE_HIT_BIT);
    }
};
// A layout of one descriptor set and one push-constant block seen by `stages`.
VkPipelineLayout create_pipeline_layout(Device& device, VkDescriptorSetLayout set_layout,
                                        VkShaderStageFlags stages, uint32_t push_constant_bytes);

class ShaderModule {
  public:
    ShaderModule(Device& device, std::span<const uint32_t> spirv);
    ~ShaderModule();
    ShaderModule(const ShaderModule&) = delete;
    ShaderModule& operator=(const ShaderModule&) = delete;
    VkShaderModule handle() const { return module_; }

  private:
    Device& device_;
    VkShaderModule module_ = VK_NULL_HANDLE;
};

// A VkPipelineCache loaded from and saved to a file (per device and driver).
class PipelineCache {
  public:
    PipelineCache(Device& device, std::filesystem::path file);
    ~PipelineCache();  // saves atomically; errors are reported on stderr, not thrown
    PipelineCache(const PipelineCache&) = delete;
    PipelineCache& operator=(const PipelineCache&) = delete;
    VkPipelineCache handle() const { return cache_; }
    size_t loaded_bytes() const { return loaded_bytes_; }
    // What was wrong with the file found, when it was rejected (empty otherwise).
    const std::string& problem() const { return problem_; }

  private:
    Device& device_;
    std::filesystem::path file_;
    std::string problem_;
    VkPipelineCache cache_ = VK_NULL_HANDLE;
    size_t loaded_bytes_ = 0;
};

// One descriptor set of a layout (TLAS and storage buffers), with its pool; written per use.
class DescriptorSet {
  public:
    DescriptorSet(Device& device, const std::vector<VkDescriptorSetLayoutBinding>& bindings);
    ~DescriptorSet();
    DescriptorSet(const DescriptorSet&) = delete;
    DescriptorSet& operator=(const DescriptorSet&) = delete;
    VkDescriptorSetLayout layout() const { return layout_; }
    VkDescriptorSet handle() const { return set_; }
    // Binds the TLAS (binding 0) and storage buffers (by binding number).
    void write(VkAccelerationStructureKHR tlas,
               const std::vector<std::pair<uint32_t, const Buffer*>>& buffers) const;
    // Binds another acceleration structure at `binding`.
    void write_structure(uint32_t binding, VkAccelerationStructureKHR structure) const;

  private:
    Device& device_;
    VkDescriptorSetLayout layout_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
};

// A compute pipeline with one descriptor set and a push-constant block (the ray-query probe).
class ComputePipeline {
  public:
    ComputePipeline(Device& device, const ShaderModule& shader,
                    const std::vector<VkDescriptorSetLayoutBinding>& bindings, uint32_t push_constant_bytes,
                    VkPipelineCache cache);
    ~ComputePipeline();
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;
    VkPipeline handle() const { return pipeline_; }
    VkPipelineLayout layout() const { return layout_; }
    const DescriptorSet& descriptors() const { return set_; }
    // The driver found the pipeline in the pipeline cache (VkPipelineCreationFeedback).
    bool cache_hit() const { return cache_hit_; }

  private:
    Device& device_;
    DescriptorSet set_;
    bool cache_hit_ = false;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

struct HitGroupShaders {
    bool procedural = false;  // VK_RAY_TRACING_SHADER_GROUP_TYPE_PROCEDURAL_HIT_GROUP_KHR
    bool closest_hit = true;
    bool any_hit = false;
    bool intersection = false;
    uint32_t any_hit_action = 0;  // written into the shader record
};

// Descriptor bindings of the probe set: 0 TLAS, 1 rays, 2 hit records, 3 built-ins,
// 4 invocation log, 5 AABB table, 8 fetched positions. Only the bindings a pipeline uses are declared.
struct ProbeBindings {
    bool builtins = false;
    bool log = false;
    bool aabb_table = false;
    bool positions = false;
};

struct PipelineDescription {
    const ShaderModule* raygen = nullptr;
    const ShaderModule* miss = nullptr;
    const ShaderModule* closest_hit = nullptr;
    const ShaderModule* any_hit = nullptr;  // null when no group uses it
    const ShaderModule* intersection = nullptr;
    std::vector<HitGroupShaders> hit_groups;
    uint32_t miss_shaders = 1;
    VkPipelineCreateFlags flags = 0;  // skip triangles / skip AABBs
    ProbeBindings bindings;
    // When not empty, the descriptor bindings instead of those of `bindings` (ray-query stages).
    std::vector<VkDescriptorSetLayoutBinding> custom_bindings;
    uint32_t push_constant_bytes = 24;
};

class RayTracingPipeline {
  public:
    RayTracingPipeline(Device& device, Commands& commands, const PipelineDescription& description,
                       VkPipelineCache cache);
    ~RayTracingPipeline();
    RayTracingPipeline(const RayTracingPipeline&) = delete;
    RayTracingPipeline& operator=(const RayTracingPipeline&) = delete;

    VkPipeline handle() const { return pipeline_; }
    VkPipelineLayout layout() const { return layout_; }
    const DescriptorSet& descriptors() const { return *set_; }
    bool cache_hit() const { return cache_hit_; }
    const VkStridedDeviceAddressRegionKHR& raygen_region() const { return raygen_; }
    const VkStridedDeviceAddressRegionKHR& miss_region() const { return miss_; }
    const VkStridedDeviceAddressRegionKHR& hit_region() const { return hit_; }
    const VkStridedDeviceAddressRegionKHR& callable_region() const { return callable_; }

  private:
    Device& device_;
    std::unique_ptr<DescriptorSet> set_;
    bool cache_hit_ = false;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    Buffer sbt_;
    VkStridedDeviceAddressRegionKHR raygen_{}, miss_{}, hit_{}, callable_{};
};

}  // namespace asb::vk
