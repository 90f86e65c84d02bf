// What `asbench --version` prints.
#pragma once

#include <string>

namespace asb::cli {

// "asbench VERSION", then the git commit ("unknown" outside a git checkout, "-dirty" with
// uncommitted changes), the build type and the Vulkan headers version, one per line.
std::string version_text();

}  // namespace asb::cli
