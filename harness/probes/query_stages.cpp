#include "probes/query_stages.hpp"

#include <cstring>
#include <stdexcept>

namespace asb::probes {

std::string query_stage_lacks(model::Api api, const vk::Capabilities& caps) {
    if (!model::is_ray_query(api)) return "";
    if (!caps.ray_query) return "ray query";
    if (api == model::Api::ray_query_fragment && !caps.fragment_stores)
        return "fragmentStoresAndAtomics (the fragment-stage probe writes storage buffers)";
    if (api == model::Api::ray_query_vertex && !caps.vertex_stores)
        return "vertexPipelineStoresAndAtomics (the vertex-stage probe writes storage buffers)";
    return "";
}

void enable_query_stage(model::Api api, vk::DeviceFeatures& features) {
    if (!model::is_ray_query(api)) return;
    features.ray_query = true;
    if (api == model::Api::ray_query_fragment) features.fragment_stores = true;
    if (api == model::Api::ray_query_vertex) features.vertex_stores = true;
}

std::string query_module(model::Api api, bool log, bool positions) {
    const std::string suffix = std::string(log ? ".log" : "") + (positions ? ".positions" : "");
    switch (api) {
        case model::Api::ray_query:
            return "probe.comp" + suffix;
        case model::Api::ray_query_fragment:
            return "query_fragment.frag" + suffix;
        case model::Api::ray_query_vertex:
            return "query_vertex.vert" + suffix;
        case model::Api::ray_query_raygen:
            return "query_raygen.rgen" + suffix;
        case model::Api::ray_query_closest_hit:
            return "query_closest_hit.rchit" + suffix;
        case model::Api::pipeline:
            break;
    }
    throw std::logic_error("query_module: not a ray-query API");
}

VkShaderStageFlags query_shader_stages(model::Api api) {
    switch (api) {
        case model::Api::ray_query_fragment:
            return VK_SHADER_STAGE_FRAGMENT_BIT;
        case model::Api::ray_query_vertex:
            return VK_SHADER_STAGE_VERTEX_BIT;
        case model::Api::ray_query_raygen:
            return VK_SHADER_STAGE_RAYGEN_BIT_KHR;
        case model::Api::ray_query_closest_hit:
            return VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR |
                   VK_SHADER_STAGE_MISS_BIT_KHR;
        default:
            return VK_SHADER_STAGE_COMPUTE_BIT;
    }
}

VkPipelineStageFlags query_pipeline_stage(model::Api api) {
    switch (api) {
        case model::Api::ray_query_fragment:
            return VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
        case model::Api::ray_query_vertex:
            return VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
        case model::Api::ray_query_raygen:
        case model::Api::ray_query_closest_hit:
            return VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR;
        default:
            return VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    }
}

std::vector<VkDescriptorSetLayoutBinding> query_bindings(model::Api api, const ProbeNeeds& needs) {
    const VkShaderStageFlags s = query_shader_stages(api);
    std::vector<VkDescriptorSetLayoutBinding> b{{0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, s, nullptr},
                                                {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr},
                                                {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr}};
    if (needs.log) b.push_back({4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr});
    b.push_back({5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr});
    b.push_back({6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr});
    if (api == model::Api::ray_query_closest_hit)
        b.push_back({7, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr});
    if (needs.positions) b.push_back({8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, s, nullptr});
    return b;
}

PixelGrid fragment_grid(uint32_t rays, uint32_t launch_width, uint32_t launch_height) {
    PixelGrid g;
    if (rays == 0) return g;
    g.width = launch_height > 1 && launch_width <= fragment_grid_max ? launch_width
                                                                     : std::min(rays, fragment_grid_max);
    g.width = std::max(1u, std::min(g.width, rays));
    g.height = (rays + g.width - 1) / g.width;
    if (g.height > fragment_grid_max)
        throw std::runtime_error("a batch of " + std::to_string(rays) +
                                 " rays exceeds the fragment-stage probe's 4096 x 4096 pixels");
    return g;
}

namespace {

vk::AccelerationStructure built(vk::Device& device, vk::Commands& commands, vk::Scratch& scratch,
                                const vk::BuildInputs& inputs) {
    const auto sizes = vk::query_build_sizes(device, inputs);
    vk::AccelerationStructure s(device, inputs.type, sizes.acceleration_structure);
    vk::AsBuilder(device, commands, scratch).build(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, s);
    return s;
}

}  // namespace

TriggerStructure::TriggerStructure(vk::Device& device, vk::Commands& commands, vk::Scratch& scratch) {
    scene::BlasState state;
    scene::Geometry g;
    g.name = "trigger";
    g.flags = model::geometry_flag::opaque;
    g.primitive_count = 1;
    const float vertices[9] = {-1, -1, 1, 3, -1, 1, -1, 3, 1};
    g.triangles.vertex_count = 3;
    g.triangles.index_type = model::IndexType::none;
    g.triangles.vertex_bytes.resize(sizeof vertices);
    std::memcpy(g.triangles.vertex_bytes.data(), vertices, sizeof vertices);
    state.geometries.push_back(std::move(g));
    blas_inputs_ = vk::make_blas_inputs(device, commands, state, 0);
    blas_ = built(device, commands, scratch, blas_inputs_);
    scene::Instance instance;
    instance.blas = 0;
    tlas_inputs_ = vk::make_tlas_inputs(device, commands, {instance}, {blas_.address()}, 0);
    tlas_ = built(device, commands, scratch, tlas_inputs_);
}

}  // namespace asb::probes
