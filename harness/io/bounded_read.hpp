// Reading input files (cases, included pieces, meshes) only when they are regular files, and at
// most a bounded number of bytes: /dev/zero as an include would otherwise grow until the OOM killer
// came, and a FIFO would hang the run.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace asb::io {

// The largest input file read (default 1 GiB; `--max-input-mib` sets it for a run).
size_t max_input_bytes();
void set_max_input_bytes(size_t bytes);

// Why `path` cannot be read as an input file (empty when it can): it does not exist ("no such
// file"), is a folder, a FIFO, a device or another non-regular file, cannot be stat'ed (a symlink
// loop, no permission), or is larger than max_input_bytes().
std::string input_file_problem(const std::filesystem::path& path);
// Whether the problem is that nothing is there (a file that may be absent, an optional mesh).
bool is_absent(const std::string& problem);

// Reads `path` whole into `text` after input_file_problem(), never more than max_input_bytes();
// returns the problem, or empty.
std::string read_input_file(const std::filesystem::path& path, std::string& text);

}  // namespace asb::io
