// The ray-query probe in each shader stage (check.apis "ray_query", "ray_query@<stage>"): which
// modules, descriptor bindings and device features each stage needs, and the trigger structure
// the closest-hit stage fires its shader with. The query loop itself is shared by every stage
// (shaders/ray_query_loop.glsl).
#pragma once

#include <string>
#include <vector>

#include "model/case_model.hpp"
#include "probes/shader_variants.hpp"
#include "vulkan/acceleration.hpp"
#include "vulkan/as_builder.hpp"
#include "vulkan/context.hpp"

namespace asb::probes {

// The push-constant block of every ray-query stage (TraceParameters in ray_query_loop.glsl).
inline constexpr uint32_t ray_query_push_constant_bytes = 32;
// Width of the fragment stage's pixel grid for a 1D batch, and the largest it uses (4096 is the
// least maxFramebufferWidth / maxFramebufferHeight a device may have).
inline constexpr uint32_t fragment_grid_max = 4096;

// What the device lacks to run `api`, empty when it can: ray query, and for the vertex and
// fragment stages the feature that lets them write storage buffers.
std::string query_stage_lacks(model::Api api, const vk::Capabilities& caps);
// The device features `api` needs (on top of ray query).
void enable_query_stage(model::Api api, vk::DeviceFeatures& features);

// The SPIR-V module of the stage's probe, with or without the invocation log and the fetched
// positions.
std::string query_module(model::Api api, bool log, bool positions = false);
// The descriptor bindings of the stage's probe: 0 TLAS, 1 rays, 2 hit records, 4 log (when
// needed), 5 AABB table, 6 hit groups, for closest-hit 7 the trigger structure, and 8 the
// fetched positions (when needed).
std::vector<VkDescriptorSetLayoutBinding> query_bindings(model::Api api, const ProbeNeeds& needs);
VkShaderStageFlags query_shader_stages(model::Api api);
VkPipelineStageFlags query_pipeline_stage(model::Api api);

// The fragment stage's pixel grid for `rays` rays of a batch `launch_width` wide: the launch's
// own width when it is a 2D launch that fits, else rows of fragment_grid_max.
struct PixelGrid {
    uint32_t width = 1;
    uint32_t height = 1;
};
PixelGrid fragment_grid(uint32_t rays, uint32_t launch_width, uint32_t launch_height);

// One opaque triangle at z = 1 covering x, y in [-1, 1] (and more), in a BLAS and a TLAS of one
// instance: query_trigger.rgen's rays hit it, so the closest-hit probe runs once per ray.
class TriggerStructure {
  public:
    TriggerStructure(vk::Device& device, vk::Commands& commands, vk::Scratch& scratch);
    VkAccelerationStructureKHR tlas() const { return tlas_.handle(); }

  private:
    vk::BuildInputs blas_inputs_, tlas_inputs_;
    vk::AccelerationStructure blas_, tlas_;
};

}  // namespace asb::probes
