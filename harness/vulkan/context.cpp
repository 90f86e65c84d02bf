#include "vulkan/context.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>
#include <string_view>
#include <utility>

namespace asb::vk {
namespace {

// VK_KHR_ray_tracing_position_fetch postdates Debian 12's Vulkan headers (1.3.239); its
// feature struct is declared here from the registry so the capability can be queried.
constexpr const char* position_fetch_extension = "VK_KHR_ray_tracing_position_fetch";
// The vertex formats the case model names (model::VertexFormat): the six the spec's "Required
// Format Support" lists for VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR, then
// the optional ones.
constexpr VkFormat vertex_format_candidates[] = {
    VK_FORMAT_R32G32B32_SFLOAT,       VK_FORMAT_R32G32_SFLOAT,         VK_FORMAT_R16G16B16A16_SFLOAT,
    VK_FORMAT_R16G16B16A16_SNORM,     VK_FORMAT_R16G16_SFLOAT,         VK_FORMAT_R16G16_SNORM,
    VK_FORMAT_R32G32B32A32_SFLOAT,    VK_FORMAT_R16G16B16_SFLOAT,      VK_FORMAT_R16G16B16A16_UNORM,
    VK_FORMAT_R16G16_UNORM,           VK_FORMAT_R8G8B8A8_UNORM,        VK_FORMAT_R8G8B8A8_SNORM,
    VK_FORMAT_R8G8_UNORM,             VK_FORMAT_R8G8_SNORM,            VK_FORMAT_A2B10G10R10_UNORM_PACK32};
constexpr VkStructureType position_fetch_features_stype = static_cast<VkStructureType>(1000481000);
struct PositionFetchFeatures {
    VkStructureType sType;
    void* pNext;
    VkBool32 rayTracingPositionFetch;
};

std::string version_string(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
           std::to_string(VK_API_VERSION_PATCH(v));
}

std::string driver_version_string(uint32_t vendor, uint32_t v) {
    char buf[64];
    if (vendor == 0x10DE) {  // NVIDIA: 10.8.8.6 bits
        std::snprintf(buf, sizeof buf, "%u.%u.%u", (v >> 22) & 0x3ff, (v >> 14) & 0xff, (v >> 6) & 0xff);
    } else if (vendor == 0x8086) {  // Intel on Windows style: 18.14
        std::snprintf(buf, sizeof buf, "%u.%u", v >> 14, v & 0x3fff);
    } else {
        return version_string(v);
    }
    return buf;
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* user) {
    if (severity &
        (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
        std::string text = data->pMessageIdName ? data->pMessageIdName : "";
        text += ": ";
        text += data->pMessage ? data->pMessage : "";
        static_cast<ValidationSink*>(user)->add(std::move(text));
    }
    return VK_FALSE;
}

bool has_extension(const std::vector<VkExtensionProperties>& exts, const char* name) {
    for (const auto& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

std::vector<VkExtensionProperties> device_extensions(VkPhysicalDevice pd) {
    uint32_t n = 0;
    check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr),
          "vkEnumerateDeviceExtensionProperties");
    std::vector<VkExtensionProperties> exts(n);
    check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data()),
          "vkEnumerateDeviceExtensionProperties");
    return exts;
}

Capabilities query_capabilities(VkPhysicalDevice pd, uint32_t instance_api) {
    Capabilities c;
    auto exts = device_extensions(pd);

    VkPhysicalDeviceAccelerationStructurePropertiesKHR as_props{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR};
    VkPhysicalDeviceRayTracingPipelinePropertiesKHR rt_props{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR};
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceIDProperties ids{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props.pNext = &driver;
    driver.pNext = &ids;
    ids.pNext = &as_props;
    as_props.pNext = &rt_props;
    vkGetPhysicalDeviceProperties2(pd, &props);

    c.device_name = props.properties.deviceName;
    c.driver_name = driver.driverName;
    c.driver_info = driver.driverInfo;
    c.vendor_id = props.properties.vendorID;
    c.device_id = props.properties.deviceID;
    c.driver_version = driver_version_string(c.vendor_id, props.properties.driverVersion);
    // Mesa drivers (lavapipe reports 0.0.1 in driverVersion) name their release in driverInfo.
    if (std::string_view info = c.driver_info; info.starts_with("Mesa ")) {
        auto version = info.substr(5, info.find_first_of(" -", 5) - 5);
        if (!version.empty()) c.driver_version = std::string(version);
    }
    c.api_version_number = std::min(props.properties.apiVersion, instance_api);
    c.api_version = version_string(c.api_version_number);
    std::memcpy(c.driver_uuid, ids.driverUUID, VK_UUID_SIZE);
    std::memcpy(c.device_uuid, ids.deviceUUID, VK_UUID_SIZE);
    c.is_cpu = props.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    c.timestamp_period = props.properties.limits.timestampPeriod;
    VkPhysicalDeviceMemoryProperties memory{};
    vkGetPhysicalDeviceMemoryProperties(pd, &memory);
    for (uint32_t h = 0; h < memory.memoryHeapCount; ++h)
        if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            c.largest_device_local_heap = std::max<uint64_t>(c.largest_device_local_heap, memory.memoryHeaps[h].size);

    c.acceleration_structure = has_extension(exts, VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME) &&
                               has_extension(exts, VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME);
    c.ray_tracing_pipeline = has_extension(exts, VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME);
    bool ray_query_ext = has_extension(exts, VK_KHR_RAY_QUERY_EXTENSION_NAME);
    bool maintenance1_ext = has_extension(exts, VK_KHR_RAY_TRACING_MAINTENANCE_1_EXTENSION_NAME);
    bool position_fetch_ext = has_extension(exts, position_fetch_extension);
    bool robustness2_ext = has_extension(exts, VK_EXT_ROBUSTNESS_2_EXTENSION_NAME);

    VkPhysicalDeviceAccelerationStructureFeaturesKHR as_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    VkPhysicalDeviceRayQueryFeaturesKHR rq_f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
    VkPhysicalDeviceRayTracingMaintenance1FeaturesKHR m1_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_MAINTENANCE_1_FEATURES_KHR};
    PositionFetchFeatures pf_f{position_fetch_features_stype, nullptr, VK_FALSE};
    VkPhysicalDeviceRobustness2FeaturesEXT r2_f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ROBUSTNESS_2_FEATURES_EXT};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    void** tail = &features.pNext;
    auto chain = [&](auto& s, bool present) {
        if (!present) return;
        *tail = &s;
        tail = &s.pNext;
    };
    chain(as_f, c.acceleration_structure);
    chain(rt_f, c.ray_tracing_pipeline);
    chain(rq_f, ray_query_ext);
    chain(m1_f, maintenance1_ext);
    chain(pf_f, position_fetch_ext);
    chain(r2_f, robustness2_ext);
    vkGetPhysicalDeviceFeatures2(pd, &features);

    c.acceleration_structure = c.acceleration_structure && as_f.accelerationStructure;
    c.host_commands = c.acceleration_structure && as_f.accelerationStructureHostCommands;
    c.indirect_build = c.acceleration_structure && as_f.accelerationStructureIndirectBuild;
    c.null_descriptor = robustness2_ext && r2_f.nullDescriptor;
    c.trace_rays_indirect = c.ray_tracing_pipeline && rt_f.rayTracingPipelineTraceRaysIndirect;
    c.trace_rays_indirect2 =
        maintenance1_ext && m1_f.rayTracingMaintenance1 && m1_f.rayTracingPipelineTraceRaysIndirect2;
    c.ray_tracing_pipeline = c.ray_tracing_pipeline && rt_f.rayTracingPipeline;
    c.primitive_culling = c.ray_tracing_pipeline && rt_f.rayTraversalPrimitiveCulling;
    c.ray_query = ray_query_ext && rq_f.rayQuery;
    c.maintenance1 = maintenance1_ext && m1_f.rayTracingMaintenance1;
    c.position_fetch = position_fetch_ext && pf_f.rayTracingPositionFetch;
    c.fragment_stores = features.features.fragmentStoresAndAtomics;
    c.vertex_stores = features.features.vertexPipelineStoresAndAtomics;

    c.shader_group_handle_size = rt_props.shaderGroupHandleSize;
    c.shader_group_handle_alignment = rt_props.shaderGroupHandleAlignment;
    c.shader_group_base_alignment = rt_props.shaderGroupBaseAlignment;
    c.max_ray_recursion_depth = rt_props.maxRayRecursionDepth;
    c.max_shader_group_stride = rt_props.maxShaderGroupStride;
    c.min_scratch_offset_alignment = as_props.minAccelerationStructureScratchOffsetAlignment;
    c.max_primitive_count = as_props.maxPrimitiveCount;
    c.max_instance_count = as_props.maxInstanceCount;
    c.max_geometry_count = as_props.maxGeometryCount;
    auto& l = c.limits;
    l.max_geometry_count = as_props.maxGeometryCount;
    l.max_instance_count = as_props.maxInstanceCount;
    l.max_primitive_count = as_props.maxPrimitiveCount;
    l.max_per_stage_descriptor_acceleration_structures = as_props.maxPerStageDescriptorAccelerationStructures;
    l.max_per_stage_descriptor_update_after_bind_acceleration_structures =
        as_props.maxPerStageDescriptorUpdateAfterBindAccelerationStructures;
    l.max_descriptor_set_acceleration_structures = as_props.maxDescriptorSetAccelerationStructures;
    l.max_descriptor_set_update_after_bind_acceleration_structures =
        as_props.maxDescriptorSetUpdateAfterBindAccelerationStructures;
    l.min_acceleration_structure_scratch_offset_alignment =
        as_props.minAccelerationStructureScratchOffsetAlignment;
    l.shader_group_handle_size = rt_props.shaderGroupHandleSize;
    l.max_ray_recursion_depth = rt_props.maxRayRecursionDepth;
    l.max_shader_group_stride = rt_props.maxShaderGroupStride;
    l.shader_group_base_alignment = rt_props.shaderGroupBaseAlignment;
    l.shader_group_handle_capture_replay_size = rt_props.shaderGroupHandleCaptureReplaySize;
    l.max_ray_dispatch_invocation_count = rt_props.maxRayDispatchInvocationCount;
    l.shader_group_handle_alignment = rt_props.shaderGroupHandleAlignment;
    l.max_ray_hit_attribute_size = rt_props.maxRayHitAttributeSize;

    for (const VkFormat format : vertex_format_candidates) {
        VkFormatProperties fp{};
        vkGetPhysicalDeviceFormatProperties(pd, format, &fp);
        if (fp.bufferFeatures & VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR)
            c.vertex_formats.push_back(static_cast<uint32_t>(format));
    }

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, families.data());
    for (const auto& f : families) {
        if (f.queueFlags & VK_QUEUE_COMPUTE_BIT) {
            c.timestamp_valid_bits = f.timestampValidBits;
            break;
        }
    }
    return c;
}

}  // namespace

void ValidationSink::add(std::string message) {
    std::lock_guard lock(mutex_);
    messages_.push_back(std::move(message));
}

std::vector<std::string> ValidationSink::drain() {
    std::lock_guard lock(mutex_);
    return std::exchange(messages_, {});
}

Instance::Instance(bool validation) {
    check(volkInitialize(), "volkInitialize (is a Vulkan loader installed?)");
    api_version_ = volkGetInstanceVersion();
    if (api_version_ < VK_API_VERSION_1_2) throw std::runtime_error("the Vulkan loader is older than 1.2");

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    if (validation) {
        layers.push_back("VK_LAYER_KHRONOS_validation");
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    // Synchronization validation alongside the core checks.
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT validation_features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validation_features.enabledValidationFeatureCount = 1;
    validation_features.pEnabledValidationFeatures = enables;

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "asbench";
    app.apiVersion = std::min(api_version_, static_cast<uint32_t>(VK_API_VERSION_1_3));
    api_version_ = app.apiVersion;
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    if (validation) info.pNext = &validation_features;
    VkResult r = vkCreateInstance(&info, nullptr, &instance_);
    if (r == VK_ERROR_LAYER_NOT_PRESENT)
        throw VulkanError(
            r, "vkCreateInstance: VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
    check(r, "vkCreateInstance");
    volkLoadInstanceOnly(instance_);

    if (validation) {
        VkDebugUtilsMessengerCreateInfoEXT m{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        m.messageSeverity =
            VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        m.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        m.pfnUserCallback = on_validation_message;
        m.pUserData = &sink_;
        check(vkCreateDebugUtilsMessengerEXT(instance_, &m, nullptr, &messenger_),
              "vkCreateDebugUtilsMessengerEXT");
    }

    uint32_t n = 0;
    check(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> handles(n);
    check(vkEnumeratePhysicalDevices(instance_, &n, handles.data()), "vkEnumeratePhysicalDevices");
    for (VkPhysicalDevice pd : handles) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(pd, &p);
        if (p.apiVersion < VK_API_VERSION_1_2) continue;
        physical_devices_.push_back({pd, query_capabilities(pd, api_version_)});
    }
}

Instance::~Instance() {
    if (messenger_) vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

Device::Device(const Instance& instance, const Instance::PhysicalDevice& physical,
               const DeviceFeatures& features)
    : physical_(physical.handle), caps_(physical.caps), features_(features) {
    (void)instance;
    if (!caps_.acceleration_structure || !caps_.ray_tracing_pipeline)
        throw std::runtime_error(caps_.device_name +
                                 " has no VK_KHR_acceleration_structure / VK_KHR_ray_tracing_pipeline");

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, families.data());
    queue_family_ = UINT32_MAX;
    for (uint32_t i = 0; i < nq; ++i) {
        if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && families[i].timestampValidBits > 0) {
            queue_family_ = i;
            break;
        }
    }
    if (queue_family_ == UINT32_MAX)
        throw std::runtime_error(caps_.device_name + " has no compute queue with timestamps");

    std::vector<const char*> exts = {VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME,
                                     VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME,
                                     VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME};
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    v12.bufferDeviceAddress = VK_TRUE;
    VkPhysicalDeviceAccelerationStructureFeaturesKHR as_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
    as_f.accelerationStructure = VK_TRUE;
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    rt_f.rayTracingPipeline = VK_TRUE;
    rt_f.rayTraversalPrimitiveCulling = features.primitive_culling ? VK_TRUE : VK_FALSE;
    rt_f.rayTracingPipelineTraceRaysIndirect = features.trace_rays_indirect ? VK_TRUE : VK_FALSE;
    VkPhysicalDeviceRayQueryFeaturesKHR rq_f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
    rq_f.rayQuery = VK_TRUE;
    VkPhysicalDeviceRayTracingMaintenance1FeaturesKHR m1_f{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_MAINTENANCE_1_FEATURES_KHR};
    m1_f.rayTracingMaintenance1 = VK_TRUE;
    m1_f.rayTracingPipelineTraceRaysIndirect2 = features.trace_rays_indirect2 ? VK_TRUE : VK_FALSE;
    PositionFetchFeatures pf_f{position_fetch_features_stype, nullptr, VK_TRUE};
    VkPhysicalDeviceRobustness2FeaturesEXT r2_f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ROBUSTNESS_2_FEATURES_EXT};
    r2_f.nullDescriptor = VK_TRUE;

    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    void** tail = &f2.pNext;
    auto chain = [&](auto& s) {
        *tail = &s;
        tail = &s.pNext;
    };
    chain(v12);
    chain(as_f);
    chain(rt_f);
    auto require = [&](bool wanted, bool available, const char* what) {
        if (wanted && !available) throw std::runtime_error(caps_.device_name + " lacks " + what);
        return wanted;
    };
    if (require(features.ray_query, caps_.ray_query, "ray query")) {
        exts.push_back(VK_KHR_RAY_QUERY_EXTENSION_NAME);
        chain(rq_f);
    }
    if (require(features.maintenance1, caps_.maintenance1, "VK_KHR_ray_tracing_maintenance1")) {
        exts.push_back(VK_KHR_RAY_TRACING_MAINTENANCE_1_EXTENSION_NAME);
        chain(m1_f);
    }
    if (require(features.position_fetch, caps_.position_fetch, position_fetch_extension)) {
        exts.push_back(position_fetch_extension);
        chain(pf_f);
    }
    require(features.primitive_culling, caps_.primitive_culling, "rayTraversalPrimitiveCulling");
    if (require(features.null_descriptor, caps_.null_descriptor, "VK_EXT_robustness2 nullDescriptor")) {
        exts.push_back(VK_EXT_ROBUSTNESS_2_EXTENSION_NAME);
        chain(r2_f);
    }
    require(features.trace_rays_indirect, caps_.trace_rays_indirect, "rayTracingPipelineTraceRaysIndirect");
    if (require(features.trace_rays_indirect2, caps_.trace_rays_indirect2,
                "rayTracingPipelineTraceRaysIndirect2") &&
        !features.maintenance1)
        throw std::logic_error(
            "rayTracingPipelineTraceRaysIndirect2 is a VK_KHR_ray_tracing_maintenance1 feature");
    f2.features.fragmentStoresAndAtomics =
        require(features.fragment_stores, caps_.fragment_stores, "fragmentStoresAndAtomics") ? VK_TRUE : VK_FALSE;
    f2.features.vertexPipelineStoresAndAtomics =
        require(features.vertex_stores, caps_.vertex_stores, "vertexPipelineStoresAndAtomics") ? VK_TRUE : VK_FALSE;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = queue_family_;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.pNext = &f2;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &q;
    info.enabledExtensionCount = static_cast<uint32_t>(exts.size());
    info.ppEnabledExtensionNames = exts.data();
    check(vkCreateDevice(physical_, &info, nullptr, &device_), "vkCreateDevice");
    volkLoadDeviceTable(&fn_, device_);
    fn_.vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
}

Device::~Device() {
    if (device_) {
        fn_.vkDeviceWaitIdle(device_);
        fn_.vkDestroyDevice(device_, nullptr);
    }
}

uint32_t Device::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                             VkMemoryPropertyFlags preferred) const {
    uint32_t fallback = UINT32_MAX;
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
        if (!(type_bits & (1u << i))) continue;
        VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
        if ((f & required) != required) continue;
        if ((f & preferred) == preferred) return i;
        if (fallback == UINT32_MAX) fallback = i;
    }
    if (fallback == UINT32_MAX)
        throw std::runtime_error("no Vulkan memory type with the required properties");
    return fallback;
}

void Device::note_submission(std::chrono::steady_clock::time_point begin, std::chrono::steady_clock::time_point end) {
    const bool continues =
        any_submission_ && std::chrono::duration<double>(begin - last_end_).count() <= kBusyGapSeconds;
    if (!continues) streak_begin_ = begin;
    last_end_ = end;
    any_submission_ = true;
}

double Device::busy_streak_seconds() const {
    return any_submission_ ? std::chrono::duration<double>(last_end_ - streak_begin_).count() : 0.0;
}

VkMemoryPropertyFlags Device::memory_type_flags(uint32_t index) const {
    return memory_.memoryTypes[index].propertyFlags;
}

std::string result_name(VkResult r) {
    switch (r) {
#define ASB_CASE(x) \
    case x:         \
        return #x;
        ASB_CASE(VK_SUCCESS)
        ASB_CASE(VK_NOT_READY)
        ASB_CASE(VK_TIMEOUT)
        ASB_CASE(VK_INCOMPLETE)
        ASB_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        ASB_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        ASB_CASE(VK_ERROR_INITIALIZATION_FAILED)
        ASB_CASE(VK_ERROR_DEVICE_LOST)
        ASB_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        ASB_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        ASB_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        ASB_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        ASB_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        ASB_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        ASB_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        ASB_CASE(VK_ERROR_FRAGMENTED_POOL)
        ASB_CASE(VK_ERROR_UNKNOWN)
        ASB_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        ASB_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        ASB_CASE(VK_OPERATION_DEFERRED_KHR)
        ASB_CASE(VK_OPERATION_NOT_DEFERRED_KHR)
        ASB_CASE(VK_THREAD_IDLE_KHR)
        ASB_CASE(VK_THREAD_DONE_KHR)
#undef ASB_CASE
        default:
            return "VkResult(" + std::to_string(static_cast<int>(r)) + ")";
    }
}

}  // namespace asb::vk
