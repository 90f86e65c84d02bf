// asbench --version. ASBENCH_GIT_COMMIT comes from a header the build regenerates when the commit
// or the working tree changes (git_commit.cmake), so only this file recompiles then.
#include "cli/version.hpp"

#include <vulkan/vulkan_core.h>

#include "asbench_git_commit.hpp"

#ifndef ASBENCH_VERSION
#define ASBENCH_VERSION "0"
#endif
#ifndef ASBENCH_BUILD_TYPE
#define ASBENCH_BUILD_TYPE ""
#endif

namespace asb::cli {

std::string build_commit() {
    return ASBENCH_GIT_COMMIT;
}

std::string version_text() {
    const std::string build_type = ASBENCH_BUILD_TYPE;
    return std::string("asbench ") + ASBENCH_VERSION + "\ncommit: " + ASBENCH_GIT_COMMIT +
           "\nbuild type: " + (build_type.empty() ? "none" : build_type) +
           "\nVulkan headers: " + std::to_string(VK_API_VERSION_MAJOR(VK_HEADER_VERSION_COMPLETE)) + "." +
           std::to_string(VK_API_VERSION_MINOR(VK_HEADER_VERSION_COMPLETE)) + "." +
           std::to_string(VK_API_VERSION_PATCH(VK_HEADER_VERSION_COMPLETE));
}

}  // namespace asb::cli
