// The one place the Vulkan API is included (through volk, which loads the functions).
// Only harness/vulkan, harness/probes (device side) and harness/runner include this.
#pragma once

#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <volk.h>

#include <stdexcept>
#include <string>

namespace asb::vk {

std::string result_name(VkResult);

// A Vulkan call that failed, with what was being done.
class VulkanError : public std::runtime_error {
  public:
    VulkanError(VkResult result, const std::string& what)
        : std::runtime_error(what + ": " + result_name(result)), result_(result) {}
    VkResult result() const { return result_; }

  private:
    VkResult result_;
};

// Throws VulkanError unless `result` is VK_SUCCESS.
inline void check(VkResult result, const char* what) {
    if (result != VK_SUCCESS) throw VulkanError(result, what);
}

}  // namespace asb::vk
