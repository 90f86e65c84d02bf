// Numeric arrays read from binary files that a case references (rays, vertex positions, indices):
// NumPy's .npy format (its header gives the dtype and shape) or raw little-endian bytes whose
// dtype and shape the case states. The file's checksum (SHA-256 or XXH3-128 of every byte) is
// checked before anything is read from it, so a changed file is an error, not another case.
// No JSON here: load_binary.cpp reads the reference object and places the problems.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace asb::model::binary {

// Little-endian element types: NumPy's '<f4', '<u4' and '<u2'.
enum class Dtype { float32, uint32, uint16 };
std::string_view to_string(Dtype dtype);  // "float32", "uint32", "uint16"
std::optional<Dtype> dtype_named(std::string_view name);
std::size_t size_of(Dtype dtype);

enum class ChecksumKind { sha256, xxh3_128 };
std::string_view to_string(ChecksumKind kind);  // "sha256", "xxh3_128"

struct Request {
    std::filesystem::path path;                 // resolved
    std::string label;                          // the path as the case writes it, for messages
    std::optional<Dtype> dtype;                 // raw: required; .npy: checked against the header
    std::optional<std::vector<uint64_t>> shape;  // as dtype
    ChecksumKind checksum_kind = ChecksumKind::sha256;
    std::string checksum;  // lower-case hex
};

struct Array {
    Dtype dtype = Dtype::float32;
    std::vector<uint64_t> shape;
    std::string file;        // the whole file
    std::size_t offset = 0;  // of the first element in `file`

    std::size_t count() const;  // elements: the product of shape
    std::span<const std::byte> data() const {
        return std::as_bytes(std::span(file)).subspan(offset, count() * size_of(dtype));
    }
};

struct ReadResult {
    std::optional<Array> array;
    std::string problem;  // when array is empty: "<label>: what is wrong"
};

// Whether `path` names a .npy file (by its extension).
bool is_npy(const std::filesystem::path& path);

// Reads and checks the file: readable (io::input_file_problem), checksum, header (.npy: magic,
// version, dtype, C order, shape), and a size that is exactly the header and the shape's elements.
ReadResult read_array(const Request& request);

// 64 lower-case hex digits.
std::string sha256_hex(std::span<const std::byte> bytes);
// 32 lower-case hex digits, XXH3-128's canonical (big-endian) spelling.
std::string xxh3_128_hex(std::span<const std::byte> bytes);

// "(1000000, 8)"
std::string describe_shape(std::span<const uint64_t> shape);

}  // namespace asb::model::binary
