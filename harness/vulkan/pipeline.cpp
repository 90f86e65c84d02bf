#include "vulkan/pipeline.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "io/atomic_file.hpp"
#include "io/checked_file.hpp"

namespace asb::vk {

VkPipelineLayout create_pipeline_layout(Device& device, VkDescriptorSetLayout set_layout,
                                        VkShaderStageFlags stages, uint32_t push_constant_bytes) {
    VkPushConstantRange push{stages, 0, push_constant_bytes};
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = 1;
    info.pSetLayouts = &set_layout;
    info.pushConstantRangeCount = 1;
    info.pPushConstantRanges = &push;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    check(device.fn().vkCreatePipelineLayout(device.handle(), &info, nullptr, &layout),
          "vkCreatePipelineLayout");
    return layout;
}

ShaderModule::ShaderModule(Device& device, std::span<const uint32_t> spirv) : device_(device) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = spirv.size_bytes();
    info.pCode = spirv.data();
    check(device.fn().vkCreateShaderModule(device.handle(), &info, nullptr, &module_),
          "vkCreateShaderModule");
}

ShaderModule::~ShaderModule() {
    if (module_) device_.fn().vkDestroyShaderModule(device_.handle(), module_, nullptr);
}

namespace {

// The key of a pipeline-cache file: its own name, which names the device, driver and features.
io::Digest pipeline_cache_key(const std::filesystem::path& file) {
    const std::string name = file.filename().string();
    return io::digest_of(std::as_bytes(std::span(name.data(), name.size())));
}

constexpr const char* pipeline_cache_format = "asbench-pipeline-cache-v1";

}  // namespace

PipelineCache::PipelineCache(Device& device, std::filesystem::path file)
    : device_(device), file_(std::move(file)) {
    std::string data;
    if (!file_.empty()) {
        // Checked before the driver sees it: damaged pipeline-cache data can crash a driver.
        io::CheckedRead read = io::read_checked_file(file_, pipeline_cache_format, pipeline_cache_key(file_));
        if (read.payload) data = std::move(*read.payload);
        if (!read.problem.empty()) {
            problem_ = read.problem;
            std::fprintf(stderr, "asbench: pipeline cache rejected, starting empty: %s\n", read.problem.c_str());
        }
    }
    VkPipelineCacheCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    info.initialDataSize = data.size();
    info.pInitialData = data.empty() ? nullptr : data.data();
    VkResult r = device.fn().vkCreatePipelineCache(device.handle(), &info, nullptr, &cache_);
    if (r != VK_SUCCESS && !data.empty()) {  // a stale or foreign cache file: start empty
        info.initialDataSize = 0;
        info.pInitialData = nullptr;
        data.clear();
        r = device.fn().vkCreatePipelineCache(device.handle(), &info, nullptr, &cache_);
    }
    check(r, "vkCreatePipelineCache");
    loaded_bytes_ = data.size();
}

PipelineCache::~PipelineCache() {
    if (!cache_) return;
    const auto& fn = device_.fn();
    if (!file_.empty()) {
        size_t size = 0;
        if (fn.vkGetPipelineCacheData(device_.handle(), cache_, &size, nullptr) == VK_SUCCESS && size > 0) {
            std::string data(size, '\0');
            if (fn.vkGetPipelineCacheData(device_.handle(), cache_, &size, data.data()) == VK_SUCCESS) {
                data.resize(size);
                try {
                    io::write_checked_file(file_, pipeline_cache_format, pipeline_cache_key(file_), data);
                } catch (const std::exception& e) {
                    std::fprintf(stderr, "asbench: warning: pipeline cache not saved: %s\n", e.what());
                }
            }
        }
    }
    fn.vkDestroyPipelineCache(device_.handle(), cache_, nullptr);
}

RayTracingPipeline::RayTracingPipeline(Device& device, Commands& commands, const PipelineDescription& d,
                                       VkPipelineCache cache)
    : device_(device) {
    const auto& fn = device.fn();
    constexpr VkShaderStageFlags all_rt =
        VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_MISS_BIT_KHR | VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR |
        VK_SHADER_STAGE_ANY_HIT_BIT_KHR | VK_SHADER_STAGE_INTERSECTION_BIT_KHR;

    std::vector<VkDescriptorSetLayoutBinding> bindings;
    bindings.push_back(
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr});
    bindings.push_back({1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr});
    bindings.push_back({2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all_rt, nullptr});
    if (d.bindings.builtins) bindings.push_back({3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all_rt, nullptr});
    if (d.bindings.log) bindings.push_back({4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all_rt, nullptr});
    if (d.bindings.aabb_table)
        bindings.push_back(
            {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_INTERSECTION_BIT_KHR, nullptr});
    if (d.bindings.positions)
        bindings.push_back({8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                            VK_SHADER_STAGE_ANY_HIT_BIT_KHR | VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR, nullptr});
    if (!d.custom_bindings.empty()) bindings = d.custom_bindings;
    set_ = std::make_unique<DescriptorSet>(device, bindings);
    layout_ = create_pipeline_layout(device, set_->layout(), all_rt, d.push_constant_bytes);

    // Stages: 0 raygen, 1 miss, 2 closest-hit, then any-hit and intersection when used.
    std::vector<VkPipelineShaderStageCreateInfo> stages;
    auto add_stage = [&](const ShaderModule* m, VkShaderStageFlagBits stage) -> uint32_t {
        if (!m) return VK_SHADER_UNUSED_KHR;
        VkPipelineShaderStageCreateInfo s{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        s.stage = stage;
        s.module = m->handle();
        s.pName = "main";
        stages.push_back(s);
        return static_cast<uint32_t>(stages.size() - 1);
    };
    uint32_t rgen = add_stage(d.raygen, VK_SHADER_STAGE_RAYGEN_BIT_KHR);
    uint32_t miss = add_stage(d.miss, VK_SHADER_STAGE_MISS_BIT_KHR);
    uint32_t chit = add_stage(d.closest_hit, VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR);
    uint32_t ahit = add_stage(d.any_hit, VK_SHADER_STAGE_ANY_HIT_BIT_KHR);
    uint32_t rint = add_stage(d.intersection, VK_SHADER_STAGE_INTERSECTION_BIT_KHR);

    std::vector<VkRayTracingShaderGroupCreateInfoKHR> groups;
    auto group = [](VkRayTracingShaderGroupTypeKHR type, uint32_t general, uint32_t closest, uint32_t any,
                    uint32_t isect) {
        VkRayTracingShaderGroupCreateInfoKHR g{VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
        g.type = type;
        g.generalShader = general;
        g.closestHitShader = closest;
        g.anyHitShader = any;
        g.intersectionShader = isect;
        return g;
    };
    constexpr uint32_t unused = VK_SHADER_UNUSED_KHR;
    groups.push_back(group(VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR, rgen, unused, unused, unused));
    groups.push_back(group(VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR, miss, unused, unused, unused));
    for (const auto& h : d.hit_groups) {
        if (h.any_hit && ahit == unused)
            throw std::logic_error("hit group wants an any-hit shader the pipeline lacks");
        if (h.intersection && rint == unused)
            throw std::logic_error("hit group wants an intersection shader the pipeline lacks");
        groups.push_back(group(h.procedural ? VK_RAY_TRACING_SHADER_GROUP_TYPE_PROCEDURAL_HIT_GROUP_KHR
                                            : VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR,
                               unused, h.closest_hit ? chit : unused, h.any_hit ? ahit : unused,
                               h.procedural ? rint : unused));
    }

    VkRayTracingPipelineCreateInfoKHR info{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
    info.flags = d.flags;
    info.stageCount = static_cast<uint32_t>(stages.size());
    info.pStages = stages.data();
    info.groupCount = static_cast<uint32_t>(groups.size());
    info.pGroups = groups.data();
    info.maxPipelineRayRecursionDepth = 1;
    info.layout = layout_;
    CreationFeedback feedback;  // the driver writes it
    info.pNext = feedback.next(device);
    check(fn.vkCreateRayTracingPipelinesKHR(device.handle(), VK_NULL_HANDLE, cache, 1, &info, nullptr,
                                            &pipeline_),
          "vkCreateRayTracingPipelinesKHR");
    cache_hit_ = feedback.cache_hit();

    // Shader binding table: raygen | miss records (+ miss index) | hit records (+ group index, any-hit
    // action).
    const auto& caps = device.caps();
    const VkDeviceSize handle_size = caps.shader_group_handle_size;
    const VkDeviceSize base = caps.shader_group_base_alignment;
    std::vector<uint8_t> handles(groups.size() * handle_size);
    check(fn.vkGetRayTracingShaderGroupHandlesKHR(device.handle(), pipeline_, 0,
                                                  static_cast<uint32_t>(groups.size()), handles.size(),
                                                  handles.data()),
          "vkGetRayTracingShaderGroupHandlesKHR");
    VkDeviceSize raygen_stride = align_up(handle_size, base);
    VkDeviceSize miss_stride = align_up(handle_size + 4, caps.shader_group_handle_alignment);
    VkDeviceSize hit_stride = align_up(handle_size + 8, caps.shader_group_handle_alignment);
    VkDeviceSize miss_offset = align_up(raygen_stride, base);
    VkDeviceSize hit_offset = align_up(miss_offset + miss_stride * d.miss_shaders, base);
    VkDeviceSize total = hit_offset + hit_stride * std::max<size_t>(d.hit_groups.size(), 1);
    std::vector<std::byte> table(total);
    std::memcpy(table.data(), handles.data(), handle_size);
    for (uint32_t m = 0; m < d.miss_shaders; ++m) {
        std::byte* rec = table.data() + miss_offset + m * miss_stride;
        std::memcpy(rec, handles.data() + 1 * handle_size, handle_size);
        std::memcpy(rec + handle_size, &m, 4);
    }
    for (uint32_t h = 0; h < d.hit_groups.size(); ++h) {
        std::byte* rec = table.data() + hit_offset + h * hit_stride;
        std::memcpy(rec, handles.data() + (2 + h) * handle_size, handle_size);
        std::memcpy(rec + handle_size, &h, 4);
        std::memcpy(rec + handle_size + 4, &d.hit_groups[h].any_hit_action, 4);
    }
    sbt_ = Buffer(device, total + base,
                  VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    VkDeviceAddress start = align_up(sbt_.address(), base);
    upload(device, commands, sbt_, table, start - sbt_.address());
    raygen_ = {start, raygen_stride, raygen_stride};
    miss_ = {start + miss_offset, miss_stride, miss_stride * d.miss_shaders};
    hit_ = {start + hit_offset, hit_stride, hit_stride * d.hit_groups.size()};
    callable_ = {0, 0, 0};
}

RayTracingPipeline::~RayTracingPipeline() {
    const auto& fn = device_.fn();
    if (pipeline_) fn.vkDestroyPipeline(device_.handle(), pipeline_, nullptr);
    if (layout_) fn.vkDestroyPipelineLayout(device_.handle(), layout_, nullptr);
}

DescriptorSet::DescriptorSet(Device& device, const std::vector<VkDescriptorSetLayoutBinding>& bindings)
    : device_(device) {
    const auto& fn = device.fn();
    VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sl.bindingCount = static_cast<uint32_t>(bindings.size());
    sl.pBindings = bindings.data();
    check(fn.vkCreateDescriptorSetLayout(device.handle(), &sl, nullptr, &layout_),
          "vkCreateDescriptorSetLayout");
    uint32_t structures = 0, buffers = 0;
    for (const auto& b : bindings)
        (b.descriptorType == VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR ? structures : buffers)++;
    std::vector<VkDescriptorPoolSize> sizes;
    if (structures) sizes.push_back({VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, structures});
    if (buffers) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, buffers});
    VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dp.maxSets = 1;
    dp.poolSizeCount = static_cast<uint32_t>(sizes.size());
    dp.pPoolSizes = sizes.data();
    check(fn.vkCreateDescriptorPool(device.handle(), &dp, nullptr, &pool_), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo da{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    da.descriptorPool = pool_;
    da.descriptorSetCount = 1;
    da.pSetLayouts = &layout_;
    check(fn.vkAllocateDescriptorSets(device.handle(), &da, &set_), "vkAllocateDescriptorSets");
}

DescriptorSet::~DescriptorSet() {
    const auto& fn = device_.fn();
    if (pool_) fn.vkDestroyDescriptorPool(device_.handle(), pool_, nullptr);
    if (layout_) fn.vkDestroyDescriptorSetLayout(device_.handle(), layout_, nullptr);
}

namespace {

// The write of one acceleration structure at `binding` of `set`, chained to `as`, which points at
// `structure`: both must live until vkUpdateDescriptorSets.
VkWriteDescriptorSet structure_write(VkDescriptorSet set, uint32_t binding, const VkAccelerationStructureKHR& structure,
                                     VkWriteDescriptorSetAccelerationStructureKHR& as) {
    as = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
    as.accelerationStructureCount = 1;
    as.pAccelerationStructures = &structure;
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.pNext = &as;
    w.dstSet = set;
    w.dstBinding = binding;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
    return w;
}

}  // namespace

void DescriptorSet::write_structure(uint32_t binding, VkAccelerationStructureKHR structure) const {
    VkWriteDescriptorSetAccelerationStructureKHR as{};
    const VkWriteDescriptorSet w = structure_write(set_, binding, structure, as);
    device_.fn().vkUpdateDescriptorSets(device_.handle(), 1, &w, 0, nullptr);
}

void DescriptorSet::write(VkAccelerationStructureKHR tlas,
                          const std::vector<std::pair<uint32_t, const Buffer*>>& buffers) const {
    std::vector<VkWriteDescriptorSet> writes;
    std::vector<VkDescriptorBufferInfo> infos(buffers.size());
    VkWriteDescriptorSetAccelerationStructureKHR as{};
    writes.push_back(structure_write(set_, 0, tlas, as));
    for (size_t i = 0; i < buffers.size(); ++i) {
        infos[i] = {buffers[i].second->handle(), 0, VK_WHOLE_SIZE};
        VkWriteDescriptorSet b{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        b.dstSet = set_;
        b.dstBinding = buffers[i].first;
        b.descriptorCount = 1;
        b.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        b.pBufferInfo = &infos[i];
        writes.push_back(b);
    }
    device_.fn().vkUpdateDescriptorSets(device_.handle(), static_cast<uint32_t>(writes.size()), writes.data(),
                                        0, nullptr);
}

ComputePipeline::ComputePipeline(Device& device, const ShaderModule& shader,
                                 const std::vector<VkDescriptorSetLayoutBinding>& bindings,
                                 uint32_t push_constant_bytes, VkPipelineCache cache)
    : device_(device), set_(device, bindings) {
    const auto& fn = device.fn();
    layout_ = create_pipeline_layout(device, set_.layout(), VK_SHADER_STAGE_COMPUTE_BIT, push_constant_bytes);
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = shader.handle();
    info.stage.pName = "main";
    info.layout = layout_;
    CreationFeedback feedback;  // the driver writes it
    info.pNext = feedback.next(device);
    check(fn.vkCreateComputePipelines(device.handle(), cache, 1, &info, nullptr, &pipeline_),
          "vkCreateComputePipelines");
    cache_hit_ = feedback.cache_hit();
}

ComputePipeline::~ComputePipeline() {
    const auto& fn = device_.fn();
    if (pipeline_) fn.vkDestroyPipeline(device_.handle(), pipeline_, nullptr);
    if (layout_) fn.vkDestroyPipelineLayout(device_.handle(), layout_, nullptr);
}

}  // namespace asb::vk
