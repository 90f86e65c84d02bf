// A Vulkan test with a scratch pool, an acceleration-structure builder and a scene: the structures
// a test builds live until it ends, and are destroyed before the device (VulkanTest checks that
// the validation layer saw nothing).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "scene/scene.hpp"
#include "vulkan/as_builder.hpp"
#include "vulkan_fixture.hpp"

namespace asb::testing {

class StructuresTest : public VulkanTest {
  protected:
    void SetUp() override {
        VulkanTest::SetUp();
        if (HasFatalFailure()) return;
        scratch_.emplace(device());
        builder_.emplace(device(), commands(), *scratch_);
        scene_ = make_test_scene();
    }
    void release() override {
        structures_.clear();
        inputs_.clear();
        builder_.reset();
        scratch_.reset();
    }
    // The scene the test's structures are built from.
    virtual scene::Scene make_test_scene() const = 0;

    vk::AsBuilder& builder() { return *builder_; }
    vk::Scratch& scratch() { return *scratch_; }

    // A built structure (scene BLAS `index`, or the TLAS over the structures built so far when
    // index < 0) and its build size, kept until the test ends.
    vk::AccelerationStructure& built(int index, uint32_t flags, VkDeviceSize* size = nullptr) {
        if (index >= 0) {
            inputs_.push_back(std::make_unique<vk::BuildInputs>(
                vk::make_blas_inputs(device(), commands(), scene_.blases.at(static_cast<size_t>(index)).built, flags)));
        } else {
            std::vector<VkDeviceAddress> addresses;
            for (const auto& s : structures_) addresses.push_back(s->address());
            inputs_.push_back(std::make_unique<vk::BuildInputs>(
                vk::make_tlas_inputs(device(), commands(), scene_.tlas.instances, addresses, flags)));
        }
        const vk::BuildSizes sizes = vk::query_build_sizes(device(), *inputs_.back());
        if (size) *size = sizes.acceleration_structure;
        structures_.push_back(std::make_unique<vk::AccelerationStructure>(device(), inputs_.back()->type,
                                                                          sizes.acceleration_structure));
        const double seconds = builder().build(*inputs_.back(), VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR,
                                               nullptr, *structures_.back());
        EXPECT_GE(seconds, 0.0);
        return *structures_.back();
    }
    const vk::BuildInputs& last_inputs() const { return *inputs_.back(); }

    scene::Scene scene_;

  private:
    std::optional<vk::Scratch> scratch_;
    std::optional<vk::AsBuilder> builder_;
    std::vector<std::unique_ptr<vk::BuildInputs>> inputs_;
    std::vector<std::unique_ptr<vk::AccelerationStructure>> structures_;
};

}  // namespace asb::testing
