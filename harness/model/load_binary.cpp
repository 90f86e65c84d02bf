// Arrays in binary files: a case's "positions", "indices" or "rays" may be an object naming a
// .npy or raw file (model/binary_array.hpp) instead of an inline JSON array. The bytes are read
// and checked here, at load time, into the same model values inline arrays give, so the scene and
// its content hash (the reference cache key) see exactly the file's bytes.
#include <cmath>
#include <cstring>
#include <initializer_list>

#include "io/text_format.hpp"
#include "model/binary_array.hpp"
#include "model/load_context.hpp"

namespace asb::model::load {

namespace {

namespace fs = std::filesystem;
using io::format_number;

// At most this many bad rows are named, then how many more there are.
constexpr std::size_t max_named_rows = 5;

bool is_lower_hex(std::string_view text) {
    for (char c : text)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

// The reference object's keys into a request; nullopt after reporting a problem.
std::optional<binary::Request> read_request(const Source& s, const Value& v) {
    if (!check_object(v, "binary_array", "a binary array reference")) return std::nullopt;
    binary::Request request;
    bool ok = true;
    if (!v.has("file")) {
        v.fail("a binary array reference needs \"file\" (a .npy file, or raw little-endian bytes with \"dtype\" and \"shape\")");
        return std::nullopt;
    }
    auto file = v["file"].string("the binary file path");
    if (!file) return std::nullopt;
    if (file->empty()) {
        v["file"].fail("the binary file path must not be empty");
        return std::nullopt;
    }
    request.label = *file;
    request.path = fs::path(*file).is_relative() ? s.dir / *file : fs::path(*file);
    if (v.has("dtype")) {
        if (auto name = v["dtype"].string("the dtype")) {
            if (auto dtype = binary::dtype_named(*name))
                request.dtype = *dtype;
            else {
                v["dtype"].fail("unknown dtype " + io::quote_text(*name) + " (one of: float32, uint32, uint16)");
                ok = false;
            }
        } else {
            ok = false;
        }
    }
    if (v.has("shape")) {
        std::vector<uint64_t> shape;
        if (!v["shape"].for_each_element("shape (an array of integers)", [&](const Value& d) {
                if (auto n = d.u32("a dimension"))
                    shape.push_back(*n);
                else
                    ok = false;
            }))
            ok = false;
        request.shape = std::move(shape);
    }
    const bool has_sha = v.has("sha256"), has_xxh = v.has("xxh3_128");
    if (has_sha == has_xxh) {
        v.fail("a binary array reference needs exactly one checksum of the file: \"sha256\" or \"xxh3_128\" (lower-case hex)");
        return std::nullopt;
    }
    request.checksum_kind = has_sha ? binary::ChecksumKind::sha256 : binary::ChecksumKind::xxh3_128;
    const Value sum = v[has_sha ? "sha256" : "xxh3_128"];
    const std::size_t digits = has_sha ? 64 : 32;
    auto text = sum.string("the checksum");
    if (!text) return std::nullopt;
    if (text->size() != digits || !is_lower_hex(*text)) {
        sum.fail("expected " + std::to_string(digits) + " lower-case hex digits, found " + io::quote_text(*text));
        return std::nullopt;
    }
    request.checksum = *text;
    if (!ok) return std::nullopt;
    return request;
}

// The file read and checked against the dtypes and row widths the value accepts (widths: the
// accepted sizes of the second dimension; empty: one dimension).
std::optional<binary::Array> read_checked(const Source& s, const Value& v, std::string_view what,
                                          std::initializer_list<binary::Dtype> dtypes,
                                          std::initializer_list<uint64_t> widths, bool one_dimension_too) {
    auto request = read_request(s, v);
    if (!request) return std::nullopt;
    auto read = binary::read_array(*request);
    if (!read.array) {
        v.fail_in_named_file("binary file " + read.problem);
        return std::nullopt;
    }
    binary::Array& a = *read.array;
    bool dtype_ok = false;
    std::string dtype_list;
    for (auto d : dtypes) {
        dtype_ok = dtype_ok || d == a.dtype;
        dtype_list += (dtype_list.empty() ? "" : " or ") + std::string(binary::to_string(d));
    }
    if (!dtype_ok) {
        v.fail_in_named_file("binary file " + request->label + ": " + std::string(what) + " must be " + dtype_list + ", the file holds " +
               std::string(binary::to_string(a.dtype)));
        return std::nullopt;
    }
    bool shape_ok = (one_dimension_too && a.shape.size() == 1);
    for (auto w : widths) shape_ok = shape_ok || (a.shape.size() == 2 && a.shape[1] == w);
    if (!shape_ok) {
        std::string shapes = one_dimension_too ? "(N,)" : "";
        for (auto w : widths) shapes += (shapes.empty() ? "" : " or ") + std::string("(N, ") + std::to_string(w) + ")";
        v.fail_in_named_file("binary file " + request->label + ": " + std::string(what) + " must have shape " + shapes +
               ", the file holds " + binary::describe_shape(a.shape));
        return std::nullopt;
    }
    return std::move(a);
}

// Why row r of a ray array is not a valid ray, or "".
std::string ray_problem(const Ray& ray) {
    for (std::size_t i = 0; i < 3; ++i)
        if (!std::isfinite(ray.origin[i]) || !std::isfinite(ray.direction[i]))
            return "origin and direction must be finite (VUID-RuntimeSpirv-OpTraceRayKHR-06355)";
    if (ray.direction[0] == 0 && ray.direction[1] == 0 && ray.direction[2] == 0)
        return "the ray direction is zero; traversal is undefined for it";
    if (!(ray.tmin >= 0))
        return "tmin must be non-negative and not NaN, found " + format_number(ray.tmin) +
               " (VUID-RuntimeSpirv-OpTraceRayKHR-06356)";
    if (std::isnan(ray.tmax) || ray.tmax < ray.tmin)
        return "tmax " + format_number(ray.tmax) + " must not be less than tmin " + format_number(ray.tmin) +
               " nor NaN (VUID-RuntimeSpirv-OpTraceRayKHR-06357)";
    return "";
}

}  // namespace

bool is_binary_reference(const Value& v) {
    return v.json().is_object();
}

bool read_binary_positions(const Source& s, const Value& v, std::vector<Vec3>& out) {
    auto a = read_checked(s, v, "positions", {binary::Dtype::float32}, {3}, false);
    if (!a) return false;
    out.resize(a->shape[0]);
    std::memcpy(out.data(), a->data().data(), a->data().size());
    return true;
}

bool read_binary_indices(const Source& s, const Value& v, std::vector<uint32_t>& out) {
    auto a = read_checked(s, v, "indices", {binary::Dtype::uint32, binary::Dtype::uint16}, {3}, true);
    if (!a) return false;
    out.resize(a->count());
    const auto bytes = a->data();
    if (a->dtype == binary::Dtype::uint32) {
        std::memcpy(out.data(), bytes.data(), bytes.size());
    } else {
        for (std::size_t i = 0; i < out.size(); ++i) {
            uint16_t x = 0;
            std::memcpy(&x, bytes.data() + 2 * i, 2);
            out[i] = x;
        }
    }
    return true;
}

bool read_binary_rays(const Source& s, const Value& v, std::optional<float> tmin, std::optional<float> tmax,
                      std::vector<Ray>& out) {
    auto a = read_checked(s, v, "rays", {binary::Dtype::float32}, {6, 8}, false);
    if (!a) return false;
    const std::size_t rows = a->shape[0], width = a->shape[1];
    out.assign(rows, Ray{});
    const std::byte* data = a->data().data();
    std::size_t bad = 0;
    std::string named;
    for (std::size_t r = 0; r < rows; ++r) {
        Ray& ray = out[r];
        float row[8];
        std::memcpy(row, data + r * width * 4, width * 4);
        ray.origin = {row[0], row[1], row[2]};
        ray.direction = {row[3], row[4], row[5]};
        if (width == 8) {
            ray.tmin = row[6];
            ray.tmax = row[7];
        } else {
            if (tmin) ray.tmin = *tmin;
            if (tmax) ray.tmax = *tmax;
        }
        std::string problem = ray_problem(ray);
        if (problem.empty()) continue;
        if (++bad <= max_named_rows) named += (named.empty() ? "" : "; ") + std::string("row ") + std::to_string(r) + ": " + problem;
    }
    if (bad == 0) return true;
    v.fail_in_named_file("binary file " + v["file"].json().get<std::string>() + ": " + std::to_string(bad) + " invalid ray" +
           (bad == 1 ? "" : "s") + " (" + named + (bad > max_named_rows ? "; ..." : "") + ")");
    return false;
}

}  // namespace asb::model::load
