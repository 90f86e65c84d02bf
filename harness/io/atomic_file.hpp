// Writing files so that a reader never sees a partial one: write a temporary file beside the
// target, flush it, then rename it over the target. The one place every stage writes through.
#pragma once

#include <filesystem>
#include <string_view>

namespace asb::io {

// Throws std::runtime_error naming the path and the system error.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace asb::io
