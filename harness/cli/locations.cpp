// Where the command line finds its data: an option, an environment variable, the folder beside the
// executable (a bundle), the installed tree relative to the executable (<bin>/../share/asbench), or
// the build tree's default.
#include "cli/cli.hpp"

#ifndef ASBENCH_DEFAULT_SPIRV_DIR
#define ASBENCH_DEFAULT_SPIRV_DIR ""
#endif
#ifndef ASBENCH_DEFAULT_SOURCE_DIR
#define ASBENCH_DEFAULT_SOURCE_DIR ""
#endif
// The installed data folder relative to the installed executable's folder (GNUInstallDirs).
#ifndef ASBENCH_INSTALL_DATA_FROM_BIN
#define ASBENCH_INSTALL_DATA_FROM_BIN "../share/asbench"
#endif

namespace asb::cli {
namespace fs = std::filesystem;

fs::path executable_dir() {
    std::error_code ec;
    auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : p.parent_path();
}

namespace {
// <exe>/NAME when it exists (a bundle), else <exe>/../share/asbench/NAME (an installed tree);
// locate checks that the latter exists before taking it over the build tree's default.
fs::path beside_or_installed(const char* name) {
    const fs::path exe = executable_dir();
    if (exe.empty()) return {};
    std::error_code ec;
    if (fs::exists(exe / name, ec)) return exe / name;
    return (exe / ASBENCH_INSTALL_DATA_FROM_BIN / name).lexically_normal();
}
}  // namespace

fs::path locate(const std::string& option, const char* env, const fs::path& beside_exe, const fs::path& built_in) {
    if (!option.empty()) return option;
    if (const char* e = std::getenv(env); e && *e) return e;
    std::error_code ec;
    if (!beside_exe.empty() && fs::exists(beside_exe, ec)) return beside_exe;
    return built_in;
}

fs::path default_cases_dir() {
    return locate("", "ASBENCH_CASES_DIR", beside_or_installed("cases"),
                  fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "cases");
}

fs::path spirv_dir(const std::string& option) {
    return locate(option, "ASBENCH_SPIRV_DIR", beside_or_installed("spirv"), ASBENCH_DEFAULT_SPIRV_DIR);
}

fs::path baselines_dir(const std::string& option) {
    return locate(option, "ASBENCH_BASELINES_DIR", beside_or_installed("baselines"),
                  fs::path(ASBENCH_DEFAULT_SOURCE_DIR) / "baselines");
}

fs::path cache_dir(const std::string& option) {
    return locate(option, "ASBENCH_CACHE_DIR", fs::path(), ".cache/asbench");
}

}  // namespace asb::cli
