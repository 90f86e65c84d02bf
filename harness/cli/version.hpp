// What `asbench --version` prints.
#pragma once

#include <string>

namespace asb::cli {

// "asbench VERSION", then the git commit ("unknown" outside a git checkout, "-dirty" with
// uncommitted changes), the build type and the Vulkan headers version, one per line.
std::string version_text();
// The git commit the binary was built from, as --version prints it; recorded in every run's
// results, where merge checks that shards come from one build.
std::string build_commit();

}  // namespace asb::cli
