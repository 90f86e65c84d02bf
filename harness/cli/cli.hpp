// The command line's shared pieces: exit codes, where files are found, and how cases are selected.
// Each subcommand has its own file (cmd_*.cpp); main.cpp wires them to CLI11.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/case_model.hpp"
#include "result/run_result.hpp"

namespace asb::cli {

// Exit codes: 0 all passed; 1 a case failed or regressed, or the run is incomplete; 2 usage or
// input error; 3 device or environment error.
inline constexpr int exit_ok = 0, exit_failed = 1, exit_input = 2, exit_device = 3;

// The first existing of: the option, $ENV, next to the executable or in the installed tree
// relative to it (<bin>/../share/asbench), the build tree's default.
std::filesystem::path locate(const std::string& option, const char* env, const std::filesystem::path& beside_exe,
                             const std::filesystem::path& built_in);
std::filesystem::path executable_dir();
std::filesystem::path default_cases_dir();
std::filesystem::path spirv_dir(const std::string& option);
std::filesystem::path baselines_dir(const std::string& option);
std::filesystem::path cache_dir(const std::string& option);

// A file under a named folder that cannot be read (a loop of symbolic links, no permission), and why.
struct UnreadableFile {
    std::filesystem::path path;
    std::string problem;
};

// Case files named or found under named folders; `scenes/` folders hold included pieces. Files
// under a folder that cannot be read go to `unreadable` where given (the other cases still run),
// else to `errors`.
std::vector<std::filesystem::path> collect_cases(const std::vector<std::string>& args, std::vector<std::string>& errors,
                                                 std::vector<UnreadableFile>* unreadable = nullptr);

using LoadedCases = std::vector<std::pair<std::filesystem::path, model::Case>>;

struct Selection {
    std::vector<std::string> cases;  // files or folders (empty: the cases folder)
    std::string tier = "quick";
    std::vector<std::string> filters;
    std::string shard;  // "K/N"
};

// Loads every case (bad input stops everything before any device work) and keeps those the
// selection names, sorted by name; errors are appended (file:line:column and JSON pointer).
struct Selected {
    LoadedCases cases;
    std::optional<result::ShardManifest> shard;  // with --shard: which part of the whole selection
    std::vector<UnreadableFile> unreadable;      // files under the folders that could not be read
};
// With `keep_going`, files under a folder that cannot be read are returned in `unreadable` (a run
// records each as an error and runs the others); otherwise they are errors.
Selected select_cases(const Selection& selection, std::vector<std::string>& errors, bool keep_going = false);

// "1.5" -> 1.5; anything else (trailing text, nan, inf, out of range) is nullopt.
std::optional<double> parse_number(const std::string& text);
// "K/N" with 0 <= K < N < 2^32, digits only.
std::optional<std::pair<uint32_t, uint32_t>> parse_shard(const std::string& text);

std::string utc_now(const char* format);

}  // namespace asb::cli
