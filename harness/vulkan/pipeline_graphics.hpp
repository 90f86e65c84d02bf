// Graphics pipelines of the ray-query probes in the vertex and fragment stages: a render pass
// with no attachments (the probes write storage buffers only), its framebuffer, and a pipeline
// that either draws points with rasterization discarded (vertex stage) or a full-screen
// triangle (fragment stage). One descriptor set and one push-constant block, like the others.
#pragma once

#include <cstdint>
#include <vector>

#include "vulkan/pipeline.hpp"

namespace asb::vk {

struct GraphicsDescription {
    const ShaderModule* vertex = nullptr;
    // Null: the vertex stage is the probe (point list, rasterizer discard); else the fragment
    // stage is, over a full-screen triangle drawn by `vertex`.
    const ShaderModule* fragment = nullptr;
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    uint32_t push_constant_bytes = 0;
};

class GraphicsPipeline {
  public:
    GraphicsPipeline(Device& device, const GraphicsDescription& description, VkPipelineCache cache);
    ~GraphicsPipeline();
    GraphicsPipeline(const GraphicsPipeline&) = delete;
    GraphicsPipeline& operator=(const GraphicsPipeline&) = delete;
    VkPipeline handle() const { return pipeline_; }
    VkPipelineLayout layout() const { return layout_; }
    VkRenderPass render_pass() const { return render_pass_; }
    const DescriptorSet& descriptors() const { return set_; }
    bool cache_hit() const { return cache_hit_; }
    bool fragment_probe() const { return fragment_probe_; }
    // The stages that see the push constants and descriptors.
    VkShaderStageFlags probe_stages() const { return stages_; }

  private:
    Device& device_;
    DescriptorSet set_;
    bool cache_hit_ = false;
    bool fragment_probe_ = false;
    VkShaderStageFlags stages_ = 0;
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

// A framebuffer of no attachments, `width` x `height` pixels, for `render_pass`.
class Framebuffer {
  public:
    Framebuffer(Device& device, VkRenderPass render_pass, uint32_t width, uint32_t height);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;
    VkFramebuffer handle() const { return framebuffer_; }

  private:
    Device& device_;
    VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
};

}  // namespace asb::vk
