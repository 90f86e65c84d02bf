#include "runner/device_pool.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "io/text_format.hpp"

namespace asb::runner {
namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

}  // namespace

std::string baseline_key(const vk::Capabilities& caps) {
    // llvmpipe's device name carries the LLVM version and vector width; the driver name is the device.
    std::string device = caps.driver_name == "llvmpipe" ? "lavapipe" : caps.device_name;
    std::string key = lower(device + "-" + caps.driver_version);
    std::string out;
    for (char c : key) {
        bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
        char mapped = ok ? c : '-';
        if (mapped == '-' && !out.empty() && out.back() == '-') continue;
        out += mapped;
    }
    while (!out.empty() && out.back() == '-') out.pop_back();
    return out;
}

result::DeviceIdentity identity_of(const vk::Capabilities& caps) {
    result::DeviceIdentity id;
    id.name = caps.device_name;
    id.driver_name = caps.driver_name;
    id.driver_info = caps.driver_info;
    id.driver_version = caps.driver_version;
    id.vendor_id = caps.vendor_id;
    id.device_id = caps.device_id;
    id.api_version = caps.api_version;
    id.driver_uuid = io::hex_bytes(caps.driver_uuid);
    id.baseline_key = baseline_key(caps);
    return id;
}

std::string ray_tracing_pipeline_key(const probes::ShaderSet& shaders, const vk::PipelineDescription& d) {
    std::string key = "rgen " + shaders.raygen + "\nmiss " + shaders.miss + "\nchit " + shaders.closest_hit +
                      "\nahit " + shaders.any_hit.value_or("-") + "\nrint " +
                      shaders.intersection.value_or("-");
    for (const auto& g : d.hit_groups)
        key += "\ngroup procedural " + std::to_string(g.procedural) + " closest_hit " +
               std::to_string(g.closest_hit) + " any_hit " + std::to_string(g.any_hit) + " intersection " +
               std::to_string(g.intersection) + " any_hit_action " + std::to_string(g.any_hit_action);
    key += "\nmiss_shaders " + std::to_string(d.miss_shaders) + "\nflags " + std::to_string(d.flags) +
           "\nbindings builtins " + std::to_string(d.bindings.builtins) + " log " +
           std::to_string(d.bindings.log) + " aabb_table " + std::to_string(d.bindings.aabb_table) + " positions " +
           std::to_string(d.bindings.positions) +
           "\npush_constant_bytes " + std::to_string(d.push_constant_bytes);
    return key;
}

std::string compute_pipeline_key(const std::string& module_name,
                                 const std::vector<VkDescriptorSetLayoutBinding>& bindings,
                                 uint32_t push_constant_bytes) {
    std::string key = "comp " + module_name;
    for (const auto& b : bindings) {
        if (b.pImmutableSamplers)
            throw std::logic_error("compute_pipeline_key: immutable samplers are not part of the key");
        key += "\nbinding " + std::to_string(b.binding) + " type " + std::to_string(b.descriptorType) +
               " count " + std::to_string(b.descriptorCount) + " stages " + std::to_string(b.stageFlags);
    }
    key += "\npush_constant_bytes " + std::to_string(push_constant_bytes);
    return key;
}

std::string pipeline_cache_file_name(const vk::Capabilities& caps, const vk::DeviceFeatures& features) {
    const std::string enabled = std::string(features.ray_query ? "q" : "") +
                                (features.maintenance1 ? "m" : "") + (features.primitive_culling ? "c" : "") +
                                (features.position_fetch ? "p" : "") + (features.fragment_stores ? "f" : "") +
                                (features.vertex_stores ? "v" : "");
    return "pipelines-" + baseline_key(caps) + "-" + io::hex_bytes(caps.device_uuid) + "-features-" +
           (enabled.empty() ? "none" : enabled) + ".bin";
}

DeviceSession::DeviceSession(const vk::Instance& instance, const vk::Instance::PhysicalDevice& physical,
                             const vk::DeviceFeatures& features, const std::filesystem::path& cache_dir,
                             const std::filesystem::path& spirv_dir)
    : device(instance, physical, features),
      commands(device),
      scratch(device),
      pipeline_cache(device, cache_dir.empty()
                                 ? std::filesystem::path()
                                 : cache_dir / pipeline_cache_file_name(physical.caps, features)),
      spirv(spirv_dir) {}

DevicePool::DevicePool(bool validation, const std::string& selector, std::filesystem::path cache_dir,
                       std::filesystem::path spirv_dir)
    : instance_(validation), cache_dir_(std::move(cache_dir)), spirv_dir_(std::move(spirv_dir)) {
    const auto& devices = instance_.physical_devices();
    if (devices.empty())
        throw std::runtime_error("no Vulkan 1.2 device is visible (is mesa-vulkan-drivers installed?)");
    if (!selector.empty()) {
        bool numeric =
            std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); });
        if (numeric) {
            size_t i = std::stoul(selector);
            if (i >= devices.size())
                throw std::runtime_error("--device " + selector + ": only " + std::to_string(devices.size()) +
                                         " device(s) (see `asbench devices`)");
            physical_ = &devices[i];
        } else {
            for (const auto& d : devices)
                if (lower(d.caps.device_name).find(lower(selector)) != std::string::npos ||
                    lower(d.caps.driver_name).find(lower(selector)) != std::string::npos) {
                    physical_ = &d;
                    break;
                }
            if (!physical_)
                throw std::runtime_error("--device " + selector +
                                         ": no device matches (see `asbench devices`)");
        }
    } else {
        for (const auto& d : devices)
            if (d.caps.driver_name == "llvmpipe" && d.caps.acceleration_structure) physical_ = &d;
        if (!physical_)
            for (const auto& d : devices)
                if (d.caps.acceleration_structure && d.caps.ray_tracing_pipeline) {
                    physical_ = &d;
                    break;
                }
        if (!physical_) physical_ = &devices.front();
    }
    if (!physical_->caps.acceleration_structure || !physical_->caps.ray_tracing_pipeline)
        throw std::runtime_error(physical_->caps.device_name +
                                 " has no VK_KHR_acceleration_structure and VK_KHR_ray_tracing_pipeline "
                                 "(lavapipe needs Mesa >= 25 from bookworm-backports: run scripts/setup)");
}

DeviceSession& DevicePool::session(const vk::DeviceFeatures& features) {
    auto it = sessions_.find(features);
    if (it != sessions_.end()) return *it->second;
    auto s = std::make_unique<DeviceSession>(instance_, *physical_, features, cache_dir_, spirv_dir_);
    return *sessions_.emplace(features, std::move(s)).first->second;
}

}  // namespace asb::runner
