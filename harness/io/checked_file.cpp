#include "io/checked_file.hpp"

#include <cstring>
#include <fstream>

#include "io/atomic_file.hpp"

namespace asb::io {
namespace {

constexpr char magic[8] = {'A', 'S', 'B', 'C', 'A', 'C', 'H', 'E'};

void put_u64(std::string& out, uint64_t v) {
    for (int i = 0; i < 8; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

// The digest covers the key the entry answers as well as the payload: a flipped bit in the key
// would otherwise go unseen by `asbench cache verify`, which knows no key to compare with.
Digest entry_digest(const Digest& key, std::string_view payload) {
    Digester d;
    d.add_digest(key);
    d.add_bytes(std::as_bytes(std::span(payload.data(), payload.size())));
    return d.finish();
}

uint64_t get_u64(const char* p) {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
    return v;
}

struct Parsed {
    std::string format;
    Digest key, payload_digest;
    std::string payload;
};

// The file's parts, or the problem with them.
std::optional<Parsed> parse(const std::filesystem::path& path, size_t max_bytes, std::string& problem) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (error || status.type() == std::filesystem::file_type::not_found) return std::nullopt;
    if (status.type() != std::filesystem::file_type::regular) {
        problem = path.string() + ": not a regular file (a folder or a special file where a cache entry belongs)";
        return std::nullopt;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        problem = path.string() + ": cannot be read";
        return std::nullopt;
    }
    std::string bytes;
    bytes.resize(std::min<size_t>(max_bytes, std::filesystem::file_size(path, error)) + 1);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    bytes.resize(static_cast<size_t>(in.gcount()));
    if (bytes.size() > max_bytes) {
        problem = path.string() + ": larger than " + std::to_string(max_bytes) + " bytes";
        return std::nullopt;
    }
    Parsed p;
    size_t at = 0;
    auto need = [&](size_t n) {
        if (bytes.size() - at < n) {
            problem = path.string() + ": truncated (" + std::to_string(bytes.size()) + " bytes)";
            return false;
        }
        return true;
    };
    if (!need(sizeof magic + 8)) return std::nullopt;
    if (std::memcmp(bytes.data(), magic, sizeof magic) != 0) {
        problem = path.string() + ": not an asbench cache entry (no header)";
        return std::nullopt;
    }
    at = sizeof magic;
    const uint64_t name_size = get_u64(bytes.data() + at);
    at += 8;
    if (name_size > 256 || !need(name_size + 16 + 8 + 16)) {
        if (problem.empty()) problem = path.string() + ": damaged header";
        return std::nullopt;
    }
    p.format.assign(bytes.data() + at, name_size);
    at += name_size;
    p.key = {get_u64(bytes.data() + at), get_u64(bytes.data() + at + 8)};
    at += 16;
    const uint64_t payload_size = get_u64(bytes.data() + at);
    at += 8;
    p.payload_digest = {get_u64(bytes.data() + at), get_u64(bytes.data() + at + 8)};
    at += 16;
    if (bytes.size() - at != payload_size) {
        problem = path.string() + ": the payload is " + std::to_string(bytes.size() - at) + " bytes, the header says " +
                  std::to_string(payload_size) + " (truncated or extended)";
        return std::nullopt;
    }
    p.payload = bytes.substr(at);
    if (entry_digest(p.key, p.payload) != p.payload_digest) {
        problem = path.string() + ": the checksum of its key and payload does not match (damaged or edited)";
        return std::nullopt;
    }
    return p;
}

}  // namespace

void write_checked_file(const std::filesystem::path& path, std::string_view format, const Digest& key,
                        std::string_view payload) {
    std::string out(magic, sizeof magic);
    put_u64(out, format.size());
    out.append(format);
    put_u64(out, key.low);
    put_u64(out, key.high);
    put_u64(out, payload.size());
    const Digest d = entry_digest(key, payload);
    put_u64(out, d.low);
    put_u64(out, d.high);
    out.append(payload);
    write_file_atomically(path, out, Durability::cache);
}

CheckedRead read_checked_file(const std::filesystem::path& path, std::string_view format, const Digest& key,
                              size_t max_bytes) {
    CheckedRead read;
    auto parsed = parse(path, max_bytes, read.problem);
    if (!parsed) {
        read.absent = read.problem.empty();
        return read;
    }
    if (parsed->format != format) {
        read.problem = path.string() + ": an entry of format \"" + parsed->format + "\", not \"" + std::string(format) + "\"";
        return read;
    }
    if (parsed->key != key) {
        read.problem = path.string() + ": the entry answers key " + parsed->key.hex() + ", not " + key.hex();
        return read;
    }
    read.payload = std::move(parsed->payload);
    return read;
}

std::string check_file(const std::filesystem::path& path, std::string_view format, size_t max_bytes) {
    std::string problem;
    auto parsed = parse(path, max_bytes, problem);
    if (!parsed) return problem.empty() ? path.string() + ": missing" : problem;
    if (parsed->format != format)
        return path.string() + ": an entry of format \"" + parsed->format + "\", not \"" + std::string(format) + "\"";
    if (path.stem().string() != parsed->key.hex() && path.stem().string().find(parsed->key.hex()) == std::string::npos)
        return path.string() + ": named for another key than the " + parsed->key.hex() + " it holds";
    return {};
}

}  // namespace asb::io
