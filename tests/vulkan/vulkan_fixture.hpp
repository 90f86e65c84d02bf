// Test fixture of tests/vulkan: one validated instance for the process, a device per test, and
// the check that the validation layer said nothing (object leaks it reports when the device is
// destroyed included).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>

#include "vulkan/acceleration.hpp"
#include "vulkan/context.hpp"
#include "vulkan/resources.hpp"

namespace asb::testing {

inline vk::Instance& validated_instance() {
    static vk::Instance instance(true);
    return instance;
}

// The first device with acceleration structures and ray-tracing pipelines (lavapipe in CI).
inline const vk::Instance::PhysicalDevice* ray_tracing_device() {
    for (const auto& pd : validated_instance().physical_devices())
        if (pd.caps.acceleration_structure && pd.caps.ray_tracing_pipeline) return &pd;
    return nullptr;
}

class VulkanTest : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(validated_instance().validation_enabled()) << "VK_LAYER_KHRONOS_validation is not active";
        const auto* pd = ray_tracing_device();
        ASSERT_NE(pd, nullptr) << "no Vulkan device with VK_KHR_acceleration_structure and "
                                  "VK_KHR_ray_tracing_pipeline (scripts/setup installs lavapipe)";
        validated_instance().validation_messages().drain();
        device_ = std::make_unique<vk::Device>(validated_instance(), *pd, features(pd->caps));
        commands_.emplace(*device_);
    }
    // Destroys what the test left, then the device (the layer reports objects still alive), and
    // fails on any message.
    void TearDown() override {
        release();
        commands_.reset();
        device_.reset();
        for (const std::string& m : validated_instance().validation_messages().drain())
            ADD_FAILURE() << "validation: " << m;
    }
    virtual void release() {}
    // The optional features the test's device is created with.
    virtual vk::DeviceFeatures features(const vk::Capabilities&) const { return {}; }

    vk::Device& device() { return *device_; }
    vk::Commands& commands() { return *commands_; }

  private:
    std::unique_ptr<vk::Device> device_;
    std::optional<vk::Commands> commands_;
};

}  // namespace asb::testing
