// The process's device context: one Vulkan instance, the chosen physical device, and one
// logical device per distinct feature set that cases ask for (created on first use), each
// with its command pool, scratch buffer, pipeline cache, SPIR-V modules and BLAS cache.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "probes/tracer.hpp"
#include "vulkan/acceleration.hpp"
#include "vulkan/context.hpp"
#include "vulkan/pipeline.hpp"

namespace asb::runner {

class DeviceSession {
  public:
    DeviceSession(const vk::Instance& instance, const vk::Instance::PhysicalDevice& physical,
                  const vk::DeviceFeatures& features, const std::filesystem::path& cache_dir,
                  const std::filesystem::path& spirv_dir);

    vk::Device device;
    vk::Commands commands;
    vk::Scratch scratch;
    vk::PipelineCache pipeline_cache;
    probes::SpirvLibrary spirv;
    // BLASes built from identical inputs (content hash) in this run, for cases that do not
    // measure the build.
    std::map<uint64_t, std::shared_ptr<vk::AccelerationStructure>> blas_by_content;
};

class DevicePool {
  public:
    // `selector`: an index or a name substring; empty picks lavapipe when present, else the first
    // device with ray tracing. Throws std::runtime_error when none matches.
    DevicePool(bool validation, const std::string& selector, std::filesystem::path cache_dir,
               std::filesystem::path spirv_dir);

    vk::Instance& instance() { return instance_; }
    const vk::Instance::PhysicalDevice& physical() const { return *physical_; }
    DeviceSession& session(const vk::DeviceFeatures& features);
    const std::filesystem::path& cache_dir() const { return cache_dir_; }

  private:
    vk::Instance instance_;
    const vk::Instance::PhysicalDevice* physical_ = nullptr;
    std::filesystem::path cache_dir_, spirv_dir_;
    std::map<vk::DeviceFeatures, std::unique_ptr<DeviceSession>> sessions_;
};

// Lower-case hexadecimal of bytes (UUIDs in names and reports).
std::string hex_string(const uint8_t* bytes, size_t n);

// A file-name-safe key of a device and driver: "<device>-<driver-version>".
std::string baseline_key(const vk::Capabilities& caps);

}  // namespace asb::runner
