// Writing files so that a reader never sees a partial one: write a temporary file beside the
// target, flush it, then rename it over the target. The one place every stage writes through.
#pragma once

#include <filesystem>
#include <string_view>

namespace asb::io {

// durable: the temporary file is flushed to disk (fsync) before the rename, for reports and
// baselines. cache: no flush, for files whose reader checks them and recomputes a damaged one (a
// power loss can leave one empty); a crash of the process still never leaves a partial file.
enum class Durability { durable, cache };

// Throws std::runtime_error naming the path and the system error.
void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                           Durability durability = Durability::durable);

}  // namespace asb::io
