#include "io/bounded_read.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace asb::io {
namespace {

std::atomic<size_t> limit{size_t{1} << 30};
constexpr const char* absent_text = "no such file";

}  // namespace

size_t max_input_bytes() {
    return limit.load();
}

void set_max_input_bytes(size_t bytes) {
    limit.store(bytes);
}

bool is_absent(const std::string& problem) {
    return problem == absent_text;
}

std::string input_file_problem(const std::filesystem::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT || errno == ENOTDIR) return absent_text;
        if (errno == ELOOP) return "a loop of symbolic links";
        return std::string("cannot be examined: ") + std::strerror(errno);
    }
    if (S_ISDIR(st.st_mode)) return "it is a folder, not a file";
    if (S_ISFIFO(st.st_mode)) return "it is a FIFO, not a regular file";
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "it is a device, not a regular file";
    if (!S_ISREG(st.st_mode)) return "it is not a regular file";
    if (static_cast<uint64_t>(st.st_size) > max_input_bytes())
        return "it is " + std::to_string(st.st_size) + " bytes, more than the limit of " +
               std::to_string(max_input_bytes()) + " (--max-input-mib)";
    return {};
}

std::string read_input_file(const std::filesystem::path& path, std::string& text) {
    if (std::string problem = input_file_problem(path); !problem.empty()) return problem;
    std::ifstream in(path, std::ios::binary);
    if (!in) return "cannot open it";
    // In chunks, never past the limit, even if the file grows after the check.
    const size_t limit_bytes = max_input_bytes();
    text.clear();
    char chunk[1 << 16];
    while (in && text.size() <= limit_bytes) {
        in.read(chunk, static_cast<std::streamsize>(std::min(sizeof chunk, limit_bytes + 1 - text.size())));
        text.append(chunk, static_cast<size_t>(in.gcount()));
    }
    if (in.bad()) return "read error";
    if (text.size() > limit_bytes) return "it grew past the limit of " + std::to_string(limit_bytes) + " bytes";
    return {};
}

}  // namespace asb::io
