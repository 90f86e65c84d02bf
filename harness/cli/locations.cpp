// Where the command line finds its data: an option, an environment variable, the folder beside the
// executable (an installed tree), or the build tree's default.
#include "cli/cli.hpp"

#ifndef ASBENCH_DEFAULT_SPIRV_DIR
#define ASBENCH_DEFAULT_SPIRV_DIR ""
#endif
#ifndef ASBENCH_DEFAULT_SOURCE_DIR
#define ASBENCH_DEFAULT_SOURCE_DIR ""
#endif

namespace asb::cli {
namespace fs = std::filesystem;

fs::path executable_dir() {
    std::error_code ec;
    auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : p.parent_path();
}

fs::path locate(const std::string& option, const char* env, const fs::path& beside_exe, const fs::path& built_in) {
    if (!option.empty()) return option;
    if (const char* e = std::getenv(env); e && *e) return e;
    std::error_code ec;
    if (!beside_exe.empty() && fs::exists(beside_exe, ec)) return beside_exe;
    return built_in;
}

fs::path default_cases_dir() {
    return locate("", "ASBENCH_CASES_DIR", executable_dir() / "cases", fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "cases");
}

fs::path spirv_dir(const std::string& option) {
    return locate(option, "ASBENCH_SPIRV_DIR", executable_dir() / "spirv", ASBENCH_DEFAULT_SPIRV_DIR);
}

fs::path baselines_dir(const std::string& option) {
    return locate(option, "ASBENCH_BASELINES_DIR", executable_dir() / "baselines",
                  fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "baselines");
}

fs::path cache_dir(const std::string& option) {
    return locate(option, "ASBENCH_CACHE_DIR", fs::path(), ".cache/asbench");
}

}  // namespace asb::cli
