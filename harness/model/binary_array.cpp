#include "model/binary_array.hpp"

#include <bit>
#include <charconv>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <openssl/evp.h>

#include "io/bounded_read.hpp"
#include "io/digest.hpp"

namespace asb::model::binary {

static_assert(std::endian::native == std::endian::little,
              "binary arrays are little-endian and read in place on little-endian hosts only");

namespace {

constexpr std::string_view npy_magic = "\x93NUMPY";

struct DtypeName {
    Dtype dtype;
    std::string_view name, npy;
};
constexpr DtypeName dtype_names[] = {
    {Dtype::float32, "float32", "<f4"},
    {Dtype::uint32, "uint32", "<u4"},
    {Dtype::uint16, "uint16", "<u2"},
};

// What a NumPy descr that is not one of ours means, for the message.
std::string describe_descr(std::string_view descr) {
    // Appended piece by piece: "'" + std::string here trips a false -Wrestrict warning of GCC 12.
    std::string out(1, '\'');
    out += descr;
    out += '\'';
    if (!descr.empty() && descr[0] == '>')
        return out + " (big-endian; write it little-endian, e.g. a.astype('<f4'))";
    if (descr == "<f8") return out + " (float64; write it as float32: a.astype('<f4'))";
    if (descr == "<i8" || descr == "<i4") return out + " (signed; write indices as uint32: a.astype('<u4'))";
    return out;
}

std::string hex_of(const unsigned char* bytes, std::size_t n) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string out;
    out.reserve(n * 2);
    for (std::size_t i = 0; i < n; ++i) {
        out += digits[bytes[i] >> 4];
        out += digits[bytes[i] & 15];
    }
    return out;
}

// The value of `key` in a .npy header dict ("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }"):
// the text after "'key':" up to the next top-level ',' or '}', trimmed.
std::optional<std::string_view> header_field(std::string_view header, std::string_view key) {
    std::string quoted(1, '\'');
    quoted += key;
    quoted += '\'';
    auto at = header.find(quoted);
    if (at == std::string_view::npos) return std::nullopt;
    at = header.find(':', at + quoted.size());
    if (at == std::string_view::npos) return std::nullopt;
    std::size_t begin = at + 1, end = begin;
    int depth = 0;
    for (; end < header.size(); ++end) {
        const char c = header[end];
        if (c == '(') ++depth;
        if (c == ')') --depth;
        if (depth == 0 && (c == ',' || c == '}')) break;
    }
    std::string_view value = header.substr(begin, end - begin);
    while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
    while (!value.empty() && value.back() == ' ') value.remove_suffix(1);
    return value;
}

// "(1000000, 8)", "(5,)" or "()" -> the dimensions; nullopt when it is not a tuple of integers.
std::optional<std::vector<uint64_t>> parse_shape(std::string_view text) {
    if (text.size() < 2 || text.front() != '(' || text.back() != ')') return std::nullopt;
    text = text.substr(1, text.size() - 2);
    std::vector<uint64_t> shape;
    while (!text.empty()) {
        while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
        if (text.empty()) break;
        uint64_t n = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
        if (ec != std::errc() || end == text.data()) return std::nullopt;
        shape.push_back(n);
        text.remove_prefix(static_cast<std::size_t>(end - text.data()));
        while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
        if (text.empty()) break;
        if (text.front() != ',') return std::nullopt;
        text.remove_prefix(1);
    }
    return shape;
}

// The .npy header: sets dtype, shape and offset, or returns the problem.
std::string read_npy_header(const std::string& file, Array& out) {
    if (file.size() < 10 || std::string_view(file).substr(0, 6) != npy_magic)
        return "not a .npy file (it does not start with \\x93NUMPY)";
    const auto major = static_cast<unsigned char>(file[6]);
    std::size_t header_length = 0, header_start = 0;
    if (major == 1) {
        header_length = static_cast<unsigned char>(file[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(file[9])) << 8);
        header_start = 10;
    } else if (major == 2 || major == 3) {
        if (file.size() < 12) return "the .npy header is cut short";
        for (int i = 3; i >= 0; --i)
            header_length = (header_length << 8) | static_cast<unsigned char>(file[8 + static_cast<std::size_t>(i)]);
        header_start = 12;
    } else {
        return "unsupported .npy format version " + std::to_string(major) + " (1, 2 and 3 are read)";
    }
    if (header_start + header_length > file.size())
        return "the .npy header is cut short: it says " + std::to_string(header_length) + " bytes, the file has " +
               std::to_string(file.size() - header_start) + " after the preamble";
    const std::string_view header = std::string_view(file).substr(header_start, header_length);
    const auto descr = header_field(header, "descr");
    const auto order = header_field(header, "fortran_order");
    const auto shape_text = header_field(header, "shape");
    if (!descr || !order || !shape_text)
        return "the .npy header lacks 'descr', 'fortran_order' or 'shape': " + std::string(header.substr(0, 120));
    std::string_view d = *descr;
    if (d.size() >= 2 && (d.front() == '\'' || d.front() == '"')) d = d.substr(1, d.size() - 2);
    bool known = false;
    for (const auto& entry : dtype_names)
        if (entry.npy == d) {
            out.dtype = entry.dtype;
            known = true;
        }
    if (!known) return "dtype " + describe_descr(d) + " is not one of '<f4' (float32), '<u4' (uint32), '<u2' (uint16)";
    if (*order != "False") return "the array is in Fortran order; write it in C order (np.ascontiguousarray)";
    auto shape = parse_shape(*shape_text);
    if (!shape) return "the .npy shape " + std::string(*shape_text) + " is not a tuple of integers";
    out.shape = std::move(*shape);
    out.offset = header_start + header_length;
    return "";
}

std::string check_checksum(const Request& request, std::span<const std::byte> bytes) {
    const std::string actual =
        request.checksum_kind == ChecksumKind::sha256 ? sha256_hex(bytes) : xxh3_128_hex(bytes);
    if (actual == request.checksum) return "";
    return std::string(to_string(request.checksum_kind)) + " checksum mismatch: the case says " + request.checksum +
           ", the file's is " + actual;
}

}  // namespace

std::string_view to_string(Dtype dtype) {
    for (const auto& entry : dtype_names)
        if (entry.dtype == dtype) return entry.name;
    return "?";
}

std::optional<Dtype> dtype_named(std::string_view name) {
    for (const auto& entry : dtype_names)
        if (entry.name == name) return entry.dtype;
    return std::nullopt;
}

std::size_t size_of(Dtype dtype) {
    return dtype == Dtype::uint16 ? 2 : 4;
}

std::string_view to_string(ChecksumKind kind) {
    return kind == ChecksumKind::sha256 ? "sha256" : "xxh3_128";
}

std::size_t Array::count() const {
    std::size_t n = 1;
    for (uint64_t d : shape) n *= static_cast<std::size_t>(d);
    return n;
}

bool is_npy(const std::filesystem::path& path) {
    return path.extension() == ".npy";
}

std::string describe_shape(std::span<const uint64_t> shape) {
    std::string out = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
    return out + (shape.size() == 1 ? ",)" : ")");
}

ReadResult read_array(const Request& request) {
    ReadResult result;
    const auto fail = [&](std::string problem) {
        result.problem = request.label + ": " + problem;
        return result;
    };
    Array array;
    if (auto problem = io::read_input_file(request.path, array.file); !problem.empty()) return fail(problem);
    if (auto problem = check_checksum(request, std::as_bytes(std::span(array.file))); !problem.empty())
        return fail(problem);
    if (is_npy(request.path)) {
        if (auto problem = read_npy_header(array.file, array); !problem.empty()) return fail(problem);
        if (request.dtype && *request.dtype != array.dtype)
            return fail("the case says dtype " + std::string(to_string(*request.dtype)) + ", the file holds " +
                        std::string(to_string(array.dtype)));
        if (request.shape && *request.shape != array.shape)
            return fail("the case says shape " + describe_shape(*request.shape) + ", the file holds " +
                        describe_shape(array.shape));
    } else {
        if (!request.dtype || !request.shape)
            return fail("a raw binary file (not .npy) needs \"dtype\" and \"shape\" in the case");
        array.dtype = *request.dtype;
        array.shape = *request.shape;
    }
    // The product of the shape, guarded against overflow.
    std::size_t elements = 1;
    for (uint64_t d : array.shape) {
        if (d != 0 && elements > (std::size_t{1} << 40) / d) return fail("shape " + describe_shape(array.shape) + " is too large");
        elements *= static_cast<std::size_t>(d);
    }
    const std::size_t needed = array.offset + elements * size_of(array.dtype);
    if (array.file.size() != needed)
        return fail(std::string(array.file.size() < needed ? "short" : "too long") + ": " +
                    std::to_string(array.file.size()) + " bytes, where shape " + describe_shape(array.shape) + " of " +
                    std::string(to_string(array.dtype)) + " needs " + std::to_string(needed) +
                    (array.offset ? " (with the " + std::to_string(array.offset) + "-byte header)" : ""));
    result.array = std::move(array);
    return result;
}

std::string sha256_hex(std::span<const std::byte> bytes) {
    unsigned char out[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (EVP_Digest(bytes.data(), bytes.size(), out, &length, EVP_sha256(), nullptr) != 1)
        throw std::runtime_error("OpenSSL EVP_Digest(SHA-256) failed");
    return hex_of(out, length);
}

std::string xxh3_128_hex(std::span<const std::byte> bytes) {
    return io::digest_of(bytes).hex();
}

}  // namespace asb::model::binary
