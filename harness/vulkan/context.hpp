// The process's device context: a Vulkan instance, the devices it sees with their
// ray-tracing capabilities, and logical devices created with exactly the features asked for.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vulkan/required_limits.hpp"
#include "vulkan/vk.hpp"

namespace asb::vk {

// What a physical device can do, as far as this suite cares.
struct Capabilities {
    std::string device_name;
    std::string driver_name;
    std::string driver_info;
    std::string driver_version;  // decoded per vendor convention
    std::string api_version;
    uint32_t api_version_number = 0;  // the version in use: min(device, instance)
    uint32_t vendor_id = 0;
    uint32_t device_id = 0;
    uint8_t driver_uuid[VK_UUID_SIZE]{};
    uint8_t device_uuid[VK_UUID_SIZE]{};
    bool is_cpu = false;

    bool acceleration_structure = false;
    bool ray_tracing_pipeline = false;
    bool ray_query = false;
    bool position_fetch = false;
    bool maintenance1 = false;
    bool primitive_culling = false;
    bool host_commands = false;
    bool indirect_build = false;        // accelerationStructureIndirectBuild
    bool trace_rays_indirect = false;   // rayTracingPipelineTraceRaysIndirect
    bool trace_rays_indirect2 = false;  // maintenance1's rayTracingPipelineTraceRaysIndirect2
    bool null_descriptor = false;       // VK_EXT_robustness2's nullDescriptor
    bool fragment_stores = false;  // fragmentStoresAndAtomics (ray-query probe in the fragment stage)
    bool vertex_stores = false;    // vertexPipelineStoresAndAtomics (ray-query probe in the vertex stage)

    uint32_t shader_group_handle_size = 0;
    uint32_t shader_group_handle_alignment = 0;
    uint32_t shader_group_base_alignment = 0;
    uint32_t max_ray_recursion_depth = 0;
    uint32_t max_shader_group_stride = 0;
    uint32_t min_scratch_offset_alignment = 0;
    uint64_t max_primitive_count = 0;
    uint64_t max_instance_count = 0;
    uint64_t max_geometry_count = 0;
    float timestamp_period = 0;
    uint32_t timestamp_valid_bits = 0;
    uint64_t largest_device_local_heap = 0;
    // The VkFormats (of those the case model names) whose bufferFeatures include
    // VK_FORMAT_FEATURE_ACCELERATION_STRUCTURE_VERTEX_BUFFER_BIT_KHR (vkGetPhysicalDeviceFormatProperties).
    std::vector<uint32_t> vertex_formats;
    RayTracingLimits limits;  // every limit of the spec's Required Limits table for ray tracing  // bytes of
                              // the largest VK_MEMORY_HEAP_DEVICE_LOCAL_BIT heap
};

// Collects validation-layer messages; every message counts as a failure of the case that
// caused it, so the runner drains them per case.
class ValidationSink {
  public:
    void add(std::string message);
    std::vector<std::string> drain();

  private:
    std::mutex mutex_;
    std::vector<std::string> messages_;
};

class Instance {
  public:
    // `validation`: enable VK_LAYER_KHRONOS_validation with synchronization validation.
    explicit Instance(bool validation);
    ~Instance();
    Instance(const Instance&) = delete;
    Instance& operator=(const Instance&) = delete;

    VkInstance handle() const { return instance_; }
    uint32_t api_version() const { return api_version_; }
    bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
    ValidationSink& validation_messages() { return sink_; }

    struct PhysicalDevice {
        VkPhysicalDevice handle = VK_NULL_HANDLE;
        Capabilities caps;
    };
    const std::vector<PhysicalDevice>& physical_devices() const { return physical_devices_; }

  private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    uint32_t api_version_ = 0;
    ValidationSink sink_;
    std::vector<PhysicalDevice> physical_devices_;
};

// The optional features a logical device is created with; acceleration structures, ray
// tracing pipelines and buffer device addresses are always enabled.
struct DeviceFeatures {
    bool ray_query = false;
    bool maintenance1 = false;
    bool primitive_culling = false;
    bool position_fetch = false;
    bool trace_rays_indirect = false;   // rayTracingPipelineTraceRaysIndirect
    bool trace_rays_indirect2 = false;  // rayTracingPipelineTraceRaysIndirect2 (with maintenance1)
    bool null_descriptor = false;       // VK_EXT_robustness2 with nullDescriptor
    bool fragment_stores = false;
    bool vertex_stores = false;
    auto operator<=>(const DeviceFeatures&) const = default;
};

class Device {
  public:
    Device(const Instance& instance, const Instance::PhysicalDevice& physical,
           const DeviceFeatures& features);
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    VkDevice handle() const { return device_; }
    VkPhysicalDevice physical() const { return physical_; }
    const Capabilities& caps() const { return caps_; }
    const DeviceFeatures& features() const { return features_; }
    const VolkDeviceTable& fn() const { return fn_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }

    // Memory type index with all of `required` (and `preferred` where one has it), or throws.
    uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                         VkMemoryPropertyFlags preferred) const;
    VkMemoryPropertyFlags memory_type_flags(uint32_t index) const;

    // Work accounting for the ledger.
    std::atomic<uint64_t> bytes_allocated{0};

    // How long this process has kept the device busy: submissions one after another, none
    // starting more than kBusyGapSeconds after the one before it ended. Commands::submit_and_wait
    // notes each; busy_streak_seconds() is the wall time from the first of the current run of them
    // to the end of the last (0 before any). A GPU raises its clocks only after such a run has
    // lasted a while, so the steady state's warm-up counts it (measure::RepeatOptions).
    static constexpr double kBusyGapSeconds = 0.1;
    void note_submission(std::chrono::steady_clock::time_point begin, std::chrono::steady_clock::time_point end);
    double busy_streak_seconds() const;

  private:
    std::chrono::steady_clock::time_point streak_begin_{}, last_end_{};
    bool any_submission_ = false;
    VkDevice device_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    Capabilities caps_;
    DeviceFeatures features_;
    VolkDeviceTable fn_{};
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkPhysicalDeviceMemoryProperties memory_{};
};

}  // namespace asb::vk
