#include "vulkan/pipeline_graphics.hpp"

#include <stdexcept>

namespace asb::vk {
namespace {

VkRenderPass create_empty_render_pass(Device& device) {
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    info.subpassCount = 1;
    info.pSubpasses = &subpass;
    VkRenderPass pass = VK_NULL_HANDLE;
    check(device.fn().vkCreateRenderPass(device.handle(), &info, nullptr, &pass), "vkCreateRenderPass");
    return pass;
}

}  // namespace

GraphicsPipeline::GraphicsPipeline(Device& device, const GraphicsDescription& d, VkPipelineCache cache)
    : device_(device), set_(device, d.bindings), fragment_probe_(d.fragment != nullptr) {
    if (!d.vertex) throw std::logic_error("a graphics pipeline needs a vertex shader");
    const auto& fn = device.fn();
    stages_ = fragment_probe_ ? VK_SHADER_STAGE_FRAGMENT_BIT : VK_SHADER_STAGE_VERTEX_BIT;
    render_pass_ = create_empty_render_pass(device);
    layout_ = create_pipeline_layout(device, set_.layout(), stages_, d.push_constant_bytes);

    std::vector<VkPipelineShaderStageCreateInfo> stages;
    for (auto [module, stage] : {std::pair{d.vertex, VK_SHADER_STAGE_VERTEX_BIT},
                                 std::pair{d.fragment, VK_SHADER_STAGE_FRAGMENT_BIT}}) {
        if (!module) continue;
        VkPipelineShaderStageCreateInfo s{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        s.stage = stage;
        s.module = module->handle();
        s.pName = "main";
        stages.push_back(s);
    }
    VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = fragment_probe_ ? VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST : VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.rasterizerDiscardEnable = fragment_probe_ ? VK_FALSE : VK_TRUE;
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    const VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamic_states;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = static_cast<uint32_t>(stages.size());
    info.pStages = stages.data();
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &assembly;
    // With rasterization discarded the viewport, multisample and blend states are ignored
    // (VkGraphicsPipelineCreateInfo: pViewportState ... "ignored if rasterization is disabled").
    info.pViewportState = fragment_probe_ ? &viewport : nullptr;
    info.pRasterizationState = &raster;
    info.pMultisampleState = fragment_probe_ ? &multisample : nullptr;
    info.pColorBlendState = fragment_probe_ ? &blend : nullptr;
    info.pDynamicState = fragment_probe_ ? &dynamic : nullptr;
    info.layout = layout_;
    info.renderPass = render_pass_;
    info.subpass = 0;
    CreationFeedback feedback;  // the driver writes it
    info.pNext = feedback.next(device);
    check(fn.vkCreateGraphicsPipelines(device.handle(), cache, 1, &info, nullptr, &pipeline_),
          "vkCreateGraphicsPipelines");
    cache_hit_ = feedback.cache_hit();
}

GraphicsPipeline::~GraphicsPipeline() {
    const auto& fn = device_.fn();
    if (pipeline_) fn.vkDestroyPipeline(device_.handle(), pipeline_, nullptr);
    if (layout_) fn.vkDestroyPipelineLayout(device_.handle(), layout_, nullptr);
    if (render_pass_) fn.vkDestroyRenderPass(device_.handle(), render_pass_, nullptr);
}

Framebuffer::Framebuffer(Device& device, VkRenderPass render_pass, uint32_t width, uint32_t height)
    : device_(device) {
    VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    info.renderPass = render_pass;
    info.width = width;
    info.height = height;
    info.layers = 1;
    check(device.fn().vkCreateFramebuffer(device.handle(), &info, nullptr, &framebuffer_), "vkCreateFramebuffer");
}

Framebuffer::~Framebuffer() {
    if (framebuffer_) device_.fn().vkDestroyFramebuffer(device_.handle(), framebuffer_, nullptr);
}

}  // namespace asb::vk
