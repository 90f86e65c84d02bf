// Cache files that say whether they are whole and whose they are: a header (magic, the format's
// name, the key the entry answers, the payload's size and digest) before the payload. A reader
// checks every part; an entry that fails is reported by path and recomputed by the caller, never
// used (a flipped bit or a hand edit in a cached oracle would otherwise turn failures into passes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "io/digest.hpp"

namespace asb::io {

// Atomically, without a flush (io::Durability::cache: a power loss can leave it torn, which the
// reader then says). Throws std::runtime_error naming the path.
void write_checked_file(const std::filesystem::path& path, std::string_view format, const Digest& key,
                        std::string_view payload);

struct CheckedRead {
    std::optional<std::string> payload;  // when the entry is whole and answers the key
    bool absent = false;                 // no entry: nothing to report
    std::string problem;                 // otherwise, what is wrong ("<path>: ...")
};

// Reads at most max_bytes; a folder, a non-regular file, a short or long file, another format,
// another key, or a payload whose digest differs is a problem.
CheckedRead read_checked_file(const std::filesystem::path& path, std::string_view format, const Digest& key,
                              size_t max_bytes = size_t{1} << 32);

// Checks an entry without knowing its key (asbench cache verify): the problem, or empty.
std::string check_file(const std::filesystem::path& path, std::string_view format, size_t max_bytes = size_t{1} << 32);

}  // namespace asb::io
