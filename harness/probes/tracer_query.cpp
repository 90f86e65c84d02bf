// The ray-query probe's dispatch in each stage (BatchTracer::record_query): a compute dispatch,
// a draw (vertex: one point per ray; fragment: a full-screen triangle over the pixel grid), or a
// ray-tracing launch (raygen; closest-hit, fired by the trigger rays).
#include <stdexcept>

#include "probes/tracer.hpp"

namespace asb::probes {

const vk::DescriptorSet& QueryProgram::descriptors() const {
    if (compute) return compute->descriptors();
    if (graphics) return graphics->descriptors();
    if (ray_tracing) return ray_tracing->descriptors();
    throw std::logic_error("a ray-query program without a pipeline");
}

void BatchTracer::record_query(VkCommandBuffer cmd, const uint32_t (&push_in)[8], uint32_t rays,
                               const Launch& launch) const {
    // A zero-sized launch runs nothing in any stage, as vkCmdTraceRaysKHR's does.
    if (rays == 0 || batch_.zero_sized()) return;
    const auto& fn = device_.fn();
    const QueryProgram& q = *query_;
    VkDescriptorSet set = q.descriptors().handle();
    uint32_t push[8];
    std::copy(std::begin(push_in), std::end(push_in), push);
    if (q.compute) {
        fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, q.compute->handle());
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, q.compute->layout(), 0, 1, &set, 0, nullptr);
        fn.vkCmdPushConstants(cmd, q.compute->layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, push);
        fn.vkCmdDispatch(cmd, (rays + ray_query_group_size - 1) / ray_query_group_size, 1, 1);
        return;
    }
    if (q.ray_tracing) {
        const auto& p = *q.ray_tracing;
        fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, p.handle());
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, p.layout(), 0, 1, &set, 0, nullptr);
        // The layout's push-constant range is seen by every ray-tracing stage (RayTracingPipeline).
        constexpr VkShaderStageFlags all_rt = VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_MISS_BIT_KHR |
                                              VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR | VK_SHADER_STAGE_ANY_HIT_BIT_KHR |
                                              VK_SHADER_STAGE_INTERSECTION_BIT_KHR;
        fn.vkCmdPushConstants(cmd, p.layout(), all_rt, 0, sizeof push, push);
        fn.vkCmdTraceRaysKHR(cmd, &p.raygen_region(), &p.miss_region(), &p.hit_region(), &p.callable_region(),
                             launch.width, launch.height, launch.depth);
        return;
    }
    const auto& p = *q.graphics;
    // The fragment stage's pixel grid; the vertex stage draws one point per ray in a 1 x 1 area.
    const PixelGrid grid = p.fragment_probe()
                               ? fragment_grid(rays, launch.height > 1 ? launch.width : rays, launch.height)
                               : PixelGrid{};
    push[7] = grid.width;
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = p.render_pass();
    begin.framebuffer = framebuffer_ ? framebuffer_->handle() : VK_NULL_HANDLE;
    begin.renderArea = {{0, 0}, {grid.width, grid.height}};
    if (!framebuffer_) throw std::logic_error("a graphics ray-query probe without its framebuffer");
    fn.vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.handle());
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.layout(), 0, 1, &set, 0, nullptr);
    fn.vkCmdPushConstants(cmd, p.layout(), p.probe_stages(), 0, sizeof push, push);
    if (p.fragment_probe()) {
        const VkViewport viewport{0, 0, static_cast<float>(grid.width), static_cast<float>(grid.height), 0, 1};
        const VkRect2D scissor{{0, 0}, {grid.width, grid.height}};
        fn.vkCmdSetViewport(cmd, 0, 1, &viewport);
        fn.vkCmdSetScissor(cmd, 0, 1, &scissor);
        fn.vkCmdDraw(cmd, 3, 1, 0, 0);
    } else {
        fn.vkCmdDraw(cmd, rays, 1, 0, 0);
    }
    fn.vkCmdEndRenderPass(cmd);
}

}  // namespace asb::probes
