#include "model/case_loader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <system_error>

#include "model/generator_specs.hpp"
#include "model/json_document.hpp"
#include "model/load_tables.hpp"

namespace asb::model {

using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// ---- accepted keys per object kind (the $defs of cases/schema.json) -----------------------

constexpr std::string_view case_keys[] = {"name",    "description", "tags",   "tier", "requires",
                                          "include", "geometries",  "blases", "tlas", "ray_batches",
                                          "sbt",     "check",       "stress"};
constexpr std::string_view include_file_keys[] = {"include", "geometries", "blases", "tlas", "ray_batches"};
constexpr std::string_view include_tlas_keys[] = {"instances"};
constexpr std::string_view triangle_geometry_keys[] = {
    "name",          "type",       "positions", "indices", "generator", "mesh",       "vertex_format",
    "vertex_stride", "index_type", "transform", "flags",   "order",     "order_seed", "range"};
constexpr std::string_view aabb_geometry_keys[] = {"name",  "type",   "boxes", "generator",
                                                   "shape", "stride", "flags", "range"};
constexpr std::string_view mesh_keys[] = {"path", "mesh"};
constexpr std::string_view triangle_range_keys[] = {"primitive_count", "primitive_offset", "first_vertex",
                                                    "transform_offset"};
constexpr std::string_view aabb_range_keys[] = {"primitive_count", "primitive_offset"};
constexpr std::string_view blas_keys[] = {"name",    "geometries", "build_flags",
                                          "compact", "serialize",  "updates"};
constexpr std::string_view update_step_keys[] = {"geometries"};
constexpr std::string_view geometry_update_keys[] = {"geometry", "positions", "deform"};
constexpr std::string_view tlas_keys[] = {"instances", "build_flags", "frames", "frames_as_update"};
constexpr std::string_view instance_keys[] = {"transform",  "custom_index", "mask",
                                              "sbt_offset", "flags",        "blas"};
constexpr std::string_view instance_generator_keys[] = {"generator",  "transform", "custom_index", "mask",
                                                        "sbt_offset", "flags",     "blas"};
constexpr std::string_view transform_parts_keys[] = {"translate", "rotate_degrees", "scale"};
constexpr std::string_view frame_keys[] = {"motion"};
constexpr std::string_view ray_batch_keys[] = {"name",       "rays",       "generator",     "tmin",
                                               "tmax",       "flags",      "cull_mask",     "sbt_offset",
                                               "sbt_stride", "miss_index", "pipeline_flags"};
constexpr std::string_view ray_keys[] = {"origin", "direction", "tmin", "tmax"};
constexpr std::string_view sbt_keys[] = {"hit_groups", "miss_shaders"};
constexpr std::string_view hit_group_keys[] = {"closest_hit", "any_hit", "any_hit_action", "intersection"};
constexpr std::string_view check_keys[] = {"probes", "apis", "timed", "reference_sample", "tolerances"};
constexpr std::string_view tolerances_keys[] = {"k_pos", "t_abs", "bary_abs", "strict"};
constexpr std::string_view stress_keys[] = {"series", "x"};

constexpr ObjectKeys key_table[] = {
    {"case", case_keys},
    {"include_file", include_file_keys},
    {"include_tlas", include_tlas_keys},
    {"triangle_geometry", triangle_geometry_keys},
    {"aabb_geometry", aabb_geometry_keys},
    {"mesh", mesh_keys},
    {"triangle_range", triangle_range_keys},
    {"aabb_range", aabb_range_keys},
    {"blas", blas_keys},
    {"update_step", update_step_keys},
    {"geometry_update", geometry_update_keys},
    {"tlas", tlas_keys},
    {"instance", instance_keys},
    {"instance_generator", instance_generator_keys},
    {"transform_parts", transform_parts_keys},
    {"frame", frame_keys},
    {"ray_batch", ray_batch_keys},
    {"ray", ray_keys},
    {"sbt", sbt_keys},
    {"hit_group", hit_group_keys},
    {"check", check_keys},
    {"tolerances", tolerances_keys},
    {"stress", stress_keys},
};

constexpr std::string_view generator_common_key_list[] = {"kind", "seed"};

std::span<const std::string_view> keys_of(std::string_view kind) {
    for (const auto& entry : key_table)
        if (entry.object_kind == kind) return entry.keys;
    return {};
}

bool contains(std::span<const std::string_view> list, std::string_view key) {
    return std::find(list.begin(), list.end(), key) != list.end();
}

// ---- words ---------------------------------------------------------------------------------

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
        }
        std::swap(previous, current);
    }
    return previous[b.size()];
}

std::string quote_text(std::string_view s) {
    std::string out = "\"";
    for (char c : s.substr(0, 60)) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20)
            out += '?';
        else
            out += c;
    }
    if (s.size() > 60) out += "...";
    out += '"';
    return out;
}

// " (did you mean "x"?)" or " (expected one of: a, b, c)".
std::string suggestion(std::string_view found, std::span<const std::string_view> candidates) {
    std::string_view best;
    std::size_t best_distance = std::numeric_limits<std::size_t>::max();
    for (auto candidate : candidates) {
        const std::size_t d = edit_distance(found, candidate);
        if (d < best_distance) {
            best_distance = d;
            best = candidate;
        }
    }
    const std::size_t allowed = std::max<std::size_t>(2, found.size() / 3);
    if (!best.empty() && best_distance <= allowed) return "; did you mean " + quote_text(best) + "?";
    std::string list;
    for (auto candidate : candidates) {
        if (!list.empty()) list += ", ";
        list += candidate;
    }
    return "; expected one of: " + list;
}

std::string format_number(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    std::ostringstream out;
    out.precision(9);
    out << value;
    return out.str();
}

std::string describe(const Json& v) {
    switch (v.type()) {
        case Json::value_t::null:
            return "null";
        case Json::value_t::boolean:
            return v.get<bool>() ? "true" : "false";
        case Json::value_t::string:
            return "the string " + quote_text(v.get_ref<const std::string&>());
        case Json::value_t::number_unsigned:
            return "the number " + std::to_string(v.get<uint64_t>());
        case Json::value_t::number_integer:
            return "the number " + std::to_string(v.get<int64_t>());
        case Json::value_t::number_float:
            return "the number " + format_number(v.get<double>());
        case Json::value_t::array:
            return v.empty() ? "an empty array" : "an array of " + std::to_string(v.size()) + " elements";
        case Json::value_t::object:
            return v.empty() ? "an empty object" : "an object";
        default:
            return "a value";
    }
}

bool valid_name(std::string_view name) {
    if (name.empty() || name.size() > 128) return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
               c == '-' || c == '.';
    });
}

// ---- sources -------------------------------------------------------------------------------

struct Source {
    std::string label;  // file name in diagnostics
    fs::path dir;       // relative paths in it are resolved against this
    json::Document document;
};

// Where an item of the merged case came from.
struct Origin {
    const Source* source = nullptr;
    std::string pointer;
    bool valid = true;  // false: reading it failed; cross checks skip it
};

double determinant3(const Matrix3x4& m) {
    const double a = m[0], b = m[1], c = m[2];
    const double d = m[4], e = m[5], f = m[6];
    const double g = m[8], h = m[9], i = m[10];
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

// "" when fine, else why the first three columns are not invertible.
std::string transform_problem(const Matrix3x4& m) {
    double largest = 0;
    for (float x : m) {
        if (!std::isfinite(x)) return "has a non-finite element";
    }
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            largest = std::max(largest, std::fabs(static_cast<double>(m[row * 4 + col])));
    const double det = determinant3(m);
    if (largest == 0 || std::fabs(det) <= 1e-12 * largest * largest * largest)
        return "is not invertible: the determinant of its first 3 columns is " + format_number(det);
    return "";
}

class Loader {
  public:
    LoadResult load(std::string_view text, const std::string& label, const fs::path& base_dir) {
        const Source* root = parse_source(text, label, base_dir, nullptr, "");
        if (root != nullptr) {
            case_.file = label;
            read_case(*root);
            if (root_ok_) {
                apply_defaults();
                cross_check();
            }
        }
        std::stable_sort(errors_.begin(), errors_.end(), [&](const Diagnostic& a, const Diagnostic& b) {
            if (a.file != b.file) return file_rank(a.file) < file_rank(b.file);
            if (a.line != b.line) return a.line < b.line;
            return a.column < b.column;
        });
        LoadResult result;
        result.errors = std::move(errors_);
        if (result.errors.empty()) result.value = std::move(case_);
        return result;
    }

  private:
    // ---- diagnostics ----

    std::size_t file_rank(const std::string& file) const {
        for (std::size_t i = 0; i < sources_.size(); ++i)
            if (sources_[i]->label == file) return i;
        return sources_.size();
    }

    void error_at(const Source& source, const std::string& pointer, std::string message) {
        const auto position = source.document.position_of(pointer);
        errors_.push_back(
            Diagnostic{source.label, position.line, position.column, pointer, std::move(message)});
    }
    void error_at_key(const Source& source, const std::string& pointer, std::string message) {
        const auto position = source.document.key_position_of(pointer);
        errors_.push_back(
            Diagnostic{source.label, position.line, position.column, pointer, std::move(message)});
    }
    void error_at(const Origin& origin, std::string_view sub_pointer, std::string message) {
        error_at(*origin.source, origin.pointer + std::string(sub_pointer), std::move(message));
    }

    // ---- reading files ----

    const Source* parse_source(std::string_view text, const std::string& label, const fs::path& dir,
                               const Source* including, const std::string& include_pointer) {
        (void)including;
        (void)include_pointer;
        auto read = json::read_document(text);
        for (const auto& e : read.errors)
            errors_.push_back(Diagnostic{label, e.position.line, e.position.column, e.pointer, e.message});
        if (!read.document) return nullptr;
        auto source = std::make_unique<Source>(Source{label, dir, std::move(*read.document)});
        sources_.push_back(std::move(source));
        return sources_.back().get();
    }

    // ---- generic value readers ----

    bool check_object(const Source& s, const Json& v, const std::string& ptr, std::string_view kind,
                      std::string_view what) {
        if (!v.is_object()) {
            error_at(s, ptr, "expected " + std::string(what) + " (an object), found " + describe(v));
            return false;
        }
        const auto keys = keys_of(kind);
        for (const auto& [key, value] : v.items()) {
            if (contains(keys, key)) continue;
            std::string message = "unknown key " + quote_text(key) + " in " + std::string(what);
            std::string hint;
            if (kind == "triangle_geometry" && contains(keys_of("aabb_geometry"), key))
                hint = " (it belongs to AABB geometry: add \"type\": \"aabbs\")";
            else if (kind == "aabb_geometry" && contains(keys_of("triangle_geometry"), key))
                hint = " (it belongs to triangle geometry, and this geometry is \"aabbs\")";
            else if (kind == "aabb_range" && contains(keys_of("triangle_range"), key))
                hint = " (it applies to triangle geometry only)";
            else if (kind == "include_file" && contains(keys_of("case"), key))
                hint =
                    " (an included file holds only include, geometries, blases, tlas.instances and "
                    "ray_batches)";
            else if (kind == "include_tlas" && contains(keys_of("tlas"), key))
                hint = " (an included file contributes only tlas.instances)";
            else if (kind == "instance" && key == "generator")
                hint = "";
            error_at_key(s, json::child_pointer(ptr, key),
                         message + (hint.empty() ? suggestion(key, keys) : hint));
        }
        return true;
    }

    std::optional<std::string> read_string(const Source& s, const Json& v, const std::string& ptr,
                                           std::string_view what) {
        if (!v.is_string()) {
            error_at(s, ptr, "expected " + std::string(what) + " (a string), found " + describe(v));
            return std::nullopt;
        }
        return v.get<std::string>();
    }

    std::optional<std::string> read_name(const Source& s, const Json& v, const std::string& ptr,
                                         std::string_view what) {
        auto name = read_string(s, v, ptr, what);
        if (!name) return std::nullopt;
        if (!valid_name(*name)) {
            error_at(s, ptr,
                     std::string(what) + " " + quote_text(*name) +
                         " is not a valid name: use 1 to 128 letters, digits, '_', '-' or '.'");
            return std::nullopt;
        }
        return name;
    }

    std::optional<bool> read_bool(const Source& s, const Json& v, const std::string& ptr,
                                  std::string_view what) {
        if (!v.is_boolean()) {
            error_at(s, ptr, "expected " + std::string(what) + " (true or false), found " + describe(v));
            return std::nullopt;
        }
        return v.get<bool>();
    }

    // An unsigned integer in [min_value, max_value]; `limit` explains the maximum.
    std::optional<uint64_t> read_uint(const Source& s, const Json& v, const std::string& ptr,
                                      std::string_view what, uint64_t min_value, uint64_t max_value,
                                      std::string_view limit = {}) {
        uint64_t value = 0;
        if (v.is_number_unsigned()) {
            value = v.get<uint64_t>();
        } else if (v.is_number_integer()) {
            error_at(s, ptr, std::string(what) + " must be a non-negative integer, found " + describe(v));
            return std::nullopt;
        } else if (v.is_number_float()) {
            const double d = v.get<double>();
            if (d < 0 || d != std::floor(d) || d > 1.8e19) {
                error_at(s, ptr, std::string(what) + " must be a non-negative integer, found " + describe(v));
                return std::nullopt;
            }
            value = static_cast<uint64_t>(d);
        } else {
            error_at(s, ptr,
                     "expected " + std::string(what) + " (a non-negative integer), found " + describe(v));
            return std::nullopt;
        }
        if (value < min_value) {
            error_at(s, ptr,
                     std::string(what) + " must be at least " + std::to_string(min_value) + ", found " +
                         std::to_string(value));
            return std::nullopt;
        }
        if (value > max_value) {
            error_at(s, ptr,
                     std::string(what) + " must be at most " + std::to_string(max_value) +
                         (limit.empty() ? "" : " (" + std::string(limit) + ")") + ", found " +
                         std::to_string(value));
            return std::nullopt;
        }
        return value;
    }

    std::optional<uint32_t> read_u32(const Source& s, const Json& v, const std::string& ptr,
                                     std::string_view what, uint32_t min_value = 0,
                                     uint32_t max_value = 0xFFFFFFFFu, std::string_view limit = {}) {
        auto value = read_uint(s, v, ptr, what, min_value, max_value, limit.empty() ? "32 bits" : limit);
        if (!value) return std::nullopt;
        return static_cast<uint32_t>(*value);
    }

    // A number; with allow_special also the strings "nan", "inf", "-inf".
    std::optional<double> read_number(const Source& s, const Json& v, const std::string& ptr,
                                      std::string_view what, bool allow_special) {
        if (v.is_number()) return v.get<double>();
        if (allow_special && v.is_string()) {
            const auto& text = v.get_ref<const std::string&>();
            if (text == "nan") return std::numeric_limits<double>::quiet_NaN();
            if (text == "inf") return std::numeric_limits<double>::infinity();
            if (text == "-inf") return -std::numeric_limits<double>::infinity();
            error_at(s, ptr,
                     "expected " + std::string(what) + " (a number, or \"nan\", \"inf\", \"-inf\"), found " +
                         describe(v));
            return std::nullopt;
        }
        error_at(s, ptr,
                 "expected " + std::string(what) +
                     (allow_special ? " (a number, or \"nan\", \"inf\", \"-inf\")" : " (a number)") +
                     ", found " + describe(v));
        return std::nullopt;
    }

    std::optional<float> read_float(const Source& s, const Json& v, const std::string& ptr,
                                    std::string_view what, bool allow_special) {
        auto value = read_number(s, v, ptr, what, allow_special);
        if (!value) return std::nullopt;
        // Values up to half an ulp above FLT_MAX round to FLT_MAX; beyond that they would be infinite.
        constexpr double float_max = std::numeric_limits<float>::max();
        constexpr double rounding_limit = 340282356779733661637539395458142568448.0;  // 2^128 - 2^103
        if (std::isfinite(*value) && std::fabs(*value) >= rounding_limit) {
            error_at(s, ptr,
                     std::string(what) + " " + format_number(*value) +
                         " is beyond the range of a 32-bit float (write \"inf\" if infinity is meant)");
            return std::nullopt;
        }
        if (std::isfinite(*value) && std::fabs(*value) > float_max)
            return static_cast<float>(std::copysign(float_max, *value));
        return static_cast<float>(*value);
    }

    template <std::size_t N>
    std::optional<std::array<float, N>> read_float_array(const Source& s, const Json& v,
                                                         const std::string& ptr, std::string_view what,
                                                         bool allow_special) {
        if (!v.is_array() || v.size() != N) {
            error_at(s, ptr,
                     "expected " + std::string(what) + " (an array of " + std::to_string(N) +
                         " numbers), found " + describe(v));
            return std::nullopt;
        }
        std::array<float, N> out{};
        bool ok = true;
        for (std::size_t i = 0; i < N; ++i) {
            auto x = read_float(s, v[i], json::child_pointer(ptr, i), "component", allow_special);
            if (x)
                out[i] = *x;
            else
                ok = false;
        }
        if (!ok) return std::nullopt;
        return out;
    }

    const NamedValue* lookup(std::span<const NamedValue> table, std::string_view name) {
        for (const auto& entry : table)
            if (entry.name == name) return &entry;
        return nullptr;
    }

    std::vector<std::string_view> names_of(std::span<const NamedValue> table) {
        std::vector<std::string_view> names;
        for (const auto& entry : table) names.push_back(entry.name);
        return names;
    }

    std::optional<uint32_t> read_enum(const Source& s, const Json& v, const std::string& ptr,
                                      std::string_view what, std::span<const NamedValue> table) {
        auto text = read_string(s, v, ptr, what);
        if (!text) return std::nullopt;
        if (const auto* entry = lookup(table, *text)) return entry->value;
        const auto names = names_of(table);
        error_at(s, ptr, "unknown " + std::string(what) + " " + quote_text(*text) + suggestion(*text, names));
        return std::nullopt;
    }

    // A list of names, each from `table`; returns them in order (duplicates are errors).
    std::optional<std::vector<uint32_t>> read_enum_list(const Source& s, const Json& v,
                                                        const std::string& ptr, std::string_view what,
                                                        std::span<const NamedValue> table) {
        if (!v.is_array()) {
            error_at(s, ptr,
                     "expected a list of " + std::string(what) + " names (an array of strings), found " +
                         describe(v));
            return std::nullopt;
        }
        std::vector<uint32_t> out;
        std::set<std::string> seen;
        bool ok = true;
        for (std::size_t i = 0; i < v.size(); ++i) {
            const auto element_ptr = json::child_pointer(ptr, i);
            auto value = read_enum(s, v[i], element_ptr, what, table);
            if (!value) {
                ok = false;
                continue;
            }
            if (!seen.insert(v[i].get<std::string>()).second) {
                error_at(s, element_ptr,
                         std::string(what) + " " + quote_text(v[i].get<std::string>()) + " is listed twice");
                ok = false;
                continue;
            }
            out.push_back(*value);
        }
        if (!ok) return std::nullopt;
        return out;
    }

    std::optional<uint32_t> read_flag_bits(const Source& s, const Json& v, const std::string& ptr,
                                           std::string_view what, std::span<const NamedValue> table) {
        auto list = read_enum_list(s, v, ptr, what, table);
        if (!list) return std::nullopt;
        uint32_t bits = 0;
        for (auto bit : *list) bits |= bit;
        return bits;
    }

    // 12 numbers, or 3 rows of 4; with allow_parts also {"translate", "rotate_degrees", "scale"}.
    std::optional<Matrix3x4> read_transform(const Source& s, const Json& v, const std::string& ptr,
                                            bool allow_parts) {
        const std::string expected =
            allow_parts
                ? "a transform (12 numbers, 3 rows of 4, or {\"translate\", \"rotate_degrees\", \"scale\"})"
                : "a transform (12 numbers or 3 rows of 4, row-major 3x4)";
        if (v.is_object() && allow_parts) return read_transform_parts(s, v, ptr);
        if (!v.is_array()) {
            error_at(s, ptr, "expected " + expected + ", found " + describe(v));
            return std::nullopt;
        }
        Matrix3x4 m{};
        if (v.size() == 12) {
            bool ok = true;
            for (std::size_t i = 0; i < 12; ++i) {
                auto x = read_float(s, v[i], json::child_pointer(ptr, i), "a transform element", false);
                if (x)
                    m[i] = *x;
                else
                    ok = false;
            }
            if (!ok) return std::nullopt;
            return m;
        }
        if (v.size() == 3 && v[0].is_array()) {
            bool ok = true;
            for (std::size_t row = 0; row < 3; ++row) {
                auto r =
                    read_float_array<4>(s, v[row], json::child_pointer(ptr, row), "a transform row", false);
                if (!r) {
                    ok = false;
                    continue;
                }
                std::copy(r->begin(), r->end(), m.begin() + static_cast<std::ptrdiff_t>(row * 4));
            }
            if (!ok) return std::nullopt;
            return m;
        }
        error_at(s, ptr, "expected " + expected + ", found " + describe(v));
        return std::nullopt;
    }

    std::optional<Matrix3x4> read_transform_parts(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "transform_parts", "a transform shorthand")) return std::nullopt;
        std::array<double, 3> translate{0, 0, 0}, degrees{0, 0, 0}, scale{1, 1, 1};
        bool ok = true;
        if (v.contains("translate")) {
            if (auto t = read_float_array<3>(s, v["translate"], ptr + "/translate", "translate", false))
                for (int i = 0; i < 3; ++i)
                    translate[static_cast<std::size_t>(i)] = (*t)[static_cast<std::size_t>(i)];
            else
                ok = false;
        }
        if (v.contains("rotate_degrees")) {
            if (auto r = read_float_array<3>(s, v["rotate_degrees"], ptr + "/rotate_degrees",
                                             "rotate_degrees", false))
                for (int i = 0; i < 3; ++i)
                    degrees[static_cast<std::size_t>(i)] = (*r)[static_cast<std::size_t>(i)];
            else
                ok = false;
        }
        if (v.contains("scale")) {
            const auto& sv = v["scale"];
            if (sv.is_number()) {
                if (auto x = read_float(s, sv, ptr + "/scale", "scale", false))
                    scale = {*x, *x, *x};
                else
                    ok = false;
            } else if (auto sc = read_float_array<3>(s, sv, ptr + "/scale", "scale (a number or 3 numbers)",
                                                     false)) {
                scale = {(*sc)[0], (*sc)[1], (*sc)[2]};
            } else {
                ok = false;
            }
        }
        if (!ok) return std::nullopt;
        return compose_transform(translate, degrees, scale);
    }

    // ---- generators ----

    std::optional<GeneratorCall> read_generator(const Source& s, const Json& v, const std::string& ptr,
                                                GeneratorUse use) {
        const std::string what = "a " + std::string(to_string(use)) + " generator";
        if (!v.is_object()) {
            error_at(s, ptr, "expected " + what + " (an object with \"kind\"), found " + describe(v));
            return std::nullopt;
        }
        if (!v.contains("kind")) {
            error_at(s, ptr, what + " needs \"kind\"" + kinds_hint(use, ""));
            return std::nullopt;
        }
        auto kind = read_string(s, v["kind"], ptr + "/kind", "the generator kind");
        if (!kind) return std::nullopt;
        const GeneratorSpec* spec = find_generator(use, *kind);
        if (spec == nullptr) {
            std::string other;
            for (const auto& candidate : generator_specs())
                if (candidate.kind == *kind && candidate.use != use)
                    other = " (" + quote_text(*kind) + " is a generator for " +
                            std::string(to_string(candidate.use)) + ", not for " +
                            std::string(to_string(use)) + ")";
            error_at(s, ptr + "/kind",
                     "unknown " + std::string(to_string(use)) + " generator " + quote_text(*kind) +
                         (other.empty() ? kinds_hint(use, *kind) : other));
            return std::nullopt;
        }
        GeneratorCall call;
        call.kind = *kind;
        std::vector<std::string_view> accepted(generator_common_key_list,
                                               std::end(generator_common_key_list));
        const bool takes_target = generator_takes_target(use, *kind);
        if (takes_target) accepted.push_back(generator_target_key);
        for (const auto& p : spec->params) accepted.push_back(p.name);
        bool ok = true;
        for (const auto& [key, value] : v.items()) {
            const auto key_ptr = json::child_pointer(ptr, key);
            if (key == "kind") continue;
            if (key == "seed") {
                if (auto seed = read_uint(s, value, key_ptr, "seed", 0, std::numeric_limits<uint64_t>::max()))
                    call.seed = *seed;
                else
                    ok = false;
                continue;
            }
            if (takes_target && key == generator_target_key) {
                if (auto target = read_name(s, value, key_ptr, "the target geometry"))
                    call.target_geometry = *target;
                else
                    ok = false;
                continue;
            }
            const ParamSpec* param = nullptr;
            for (const auto& p : spec->params)
                if (p.name == key) param = &p;
            if (param == nullptr) {
                error_at_key(s, key_ptr,
                             "unknown parameter " + quote_text(key) + " of generator " + quote_text(*kind) +
                                 suggestion(key, accepted));
                ok = false;
                continue;
            }
            const std::string param_what = "parameter " + quote_text(key);
            auto number = read_number(s, value, key_ptr, param_what, false);
            if (!number) {
                ok = false;
                continue;
            }
            if (param->integer && *number != std::floor(*number)) {
                error_at(s, key_ptr, param_what + " must be an integer, found " + format_number(*number));
                ok = false;
                continue;
            }
            if (*number < param->min_value || *number > param->max_value) {
                error_at(s, key_ptr,
                         param_what + " of generator " + quote_text(*kind) + " must be in [" +
                             format_number(param->min_value) + ", " + format_number(param->max_value) +
                             "], found " + format_number(*number));
                ok = false;
                continue;
            }
            call.params[std::string(key)] = *number;
        }
        for (const auto& p : spec->params) {
            if (call.params.count(std::string(p.name)) != 0) continue;
            if (p.required && !v.contains(std::string(p.name))) {
                error_at(s, ptr,
                         "generator " + quote_text(*kind) + " needs parameter " + quote_text(p.name) + " (" +
                             std::string(p.description) + ")");
                ok = false;
            }
            call.params[std::string(p.name)] = p.default_value;
        }
        if (!ok) return std::nullopt;
        return call;
    }

    std::string kinds_hint(GeneratorUse use, std::string_view found) {
        std::vector<std::string_view> kinds;
        for (const auto& spec : generator_specs())
            if (spec.use == use) kinds.push_back(spec.kind);
        if (found.empty()) {
            std::string list;
            for (auto k : kinds) list += (list.empty() ? "" : ", ") + std::string(k);
            return " (one of: " + list + ")";
        }
        return suggestion(found, kinds);
    }

    // ---- the case ----

    void read_case(const Source& s) {
        const Json& root = s.document.root;
        if (!check_object(s, root, "", "case", "a case")) {
            root_ok_ = false;
            return;
        }
        if (root.contains("name")) {
            if (auto name = read_name(s, root["name"], "/name", "the case name")) case_.name = *name;
        } else {
            case_.name = fs::path(s.label).stem().string();
            if (!valid_name(case_.name)) {
                error_at(s, "",
                         "the case has no \"name\" and its file name " + quote_text(case_.name) +
                             " is not a valid name (use letters, digits, '_', '-' or '.')");
            }
        }
        if (root.contains("description"))
            if (auto d = read_string(s, root["description"], "/description", "the description"))
                case_.description = *d;
        if (root.contains("tags")) read_tags(s, root["tags"], "/tags");
        if (root.contains("tier"))
            if (auto t = read_enum(s, root["tier"], "/tier", "tier", tier_names))
                case_.tier = static_cast<Tier>(*t);
        if (root.contains("requires")) {
            if (auto list = read_enum_list(s, root["requires"], "/requires", "feature", feature_names))
                for (auto f : *list) case_.requires_features.push_back(static_cast<Feature>(f));
        }
        include_stack_.push_back(s.label);
        read_contents(s, root, true);
        include_stack_.pop_back();
        if (root.contains("sbt")) read_sbt(s, root["sbt"], "/sbt");
        if (root.contains("check")) read_check(s, root["check"], "/check");
        if (root.contains("stress")) read_stress(s, root["stress"], "/stress");
    }

    // A stress point: the series it belongs to (a name) and its finite x.
    void read_stress(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "stress", "the stress point")) return;
        StressPoint point;
        bool ok = true;
        if (!v.contains("series")) {
            error_at(s, ptr, "the stress point needs \"series\" (the name of the series it belongs to)");
            ok = false;
        } else if (auto series = read_name(s, v["series"], ptr + "/series", "the stress series")) {
            point.series = *series;
        } else {
            ok = false;
        }
        if (!v.contains("x")) {
            error_at(s, ptr, "the stress point needs \"x\" (its position along the series)");
            ok = false;
        } else if (auto x = read_number(s, v["x"], ptr + "/x", "x", false)) {
            if (!std::isfinite(*x)) {
                error_at(s, ptr + "/x", "x must be finite, found " + format_number(*x));
                ok = false;
            } else {
                point.x = *x;
            }
        } else {
            ok = false;
        }
        if (ok) case_.stress = point;
    }

    void read_tags(const Source& s, const Json& v, const std::string& ptr) {
        if (!v.is_array()) {
            error_at(s, ptr, "expected tags (an array of strings), found " + describe(v));
            return;
        }
        std::set<std::string> seen;
        for (std::size_t i = 0; i < v.size(); ++i) {
            const auto element_ptr = json::child_pointer(ptr, i);
            auto tag = read_name(s, v[i], element_ptr, "a tag");
            if (!tag) continue;
            if (!seen.insert(*tag).second) {
                error_at(s, element_ptr, "tag " + quote_text(*tag) + " is listed twice");
                continue;
            }
            case_.tags.push_back(*tag);
        }
    }

    // include, geometries, blases, tlas (instances; the rest only in the case), ray_batches.
    void read_contents(const Source& s, const Json& object, bool is_case) {
        if (object.contains("include")) read_includes(s, object["include"], "/include");
        if (object.contains("geometries")) {
            saw_geometries_ = true;
            for_each_element(s, object["geometries"], "/geometries",
                             "geometries (an array of geometry objects)",
                             [&](const Json& v, const std::string& p) { read_geometry(s, v, p); });
        }
        if (object.contains("blases")) {
            saw_blases_ = true;
            for_each_element(s, object["blases"], "/blases", "blases (an array of BLAS objects)",
                             [&](const Json& v, const std::string& p) { read_blas(s, v, p); });
        }
        if (object.contains("tlas")) {
            const Json& tlas = object["tlas"];
            if (is_case ? check_object(s, tlas, "/tlas", "tlas", "the TLAS")
                        : check_object(s, tlas, "/tlas", "include_tlas", "the TLAS of an included file")) {
                if (tlas.contains("instances")) {
                    saw_instances_ = true;
                    for_each_element(s, tlas["instances"], "/tlas/instances",
                                     "instances (an array of instance objects)",
                                     [&](const Json& v, const std::string& p) { read_instance(s, v, p); });
                }
                if (is_case) read_tlas_rest(s, tlas, "/tlas");
            }
        }
        if (object.contains("ray_batches")) {
            for_each_element(s, object["ray_batches"], "/ray_batches",
                             "ray_batches (an array of ray batch objects)",
                             [&](const Json& v, const std::string& p) { read_ray_batch(s, v, p); });
        }
    }

    template <class F>
    void for_each_element(const Source& s, const Json& v, const std::string& ptr, std::string_view what,
                          F&& f) {
        if (!v.is_array()) {
            error_at(s, ptr, "expected " + std::string(what) + ", found " + describe(v));
            return;
        }
        for (std::size_t i = 0; i < v.size(); ++i) f(v[i], json::child_pointer(ptr, i));
    }

    void read_includes(const Source& s, const Json& v, const std::string& ptr) {
        if (!v.is_array()) {
            error_at(s, ptr, "expected include (an array of relative file paths), found " + describe(v));
            return;
        }
        for (std::size_t i = 0; i < v.size(); ++i) {
            const auto element_ptr = json::child_pointer(ptr, i);
            auto relative = read_string(s, v[i], element_ptr, "an included file path");
            if (!relative) continue;
            if (relative->empty()) {
                error_at(s, element_ptr, "an included file path must not be empty");
                continue;
            }
            const fs::path written(*relative);
            const fs::path full = (s.dir / written).lexically_normal();
            const std::string label =
                (fs::path(s.label).parent_path() / written).lexically_normal().generic_string();
            if (std::find(include_stack_.begin(), include_stack_.end(), label) != include_stack_.end()) {
                error_at(s, element_ptr,
                         "include cycle: " + quote_text(label) + " is already being included");
                continue;
            }
            if (include_stack_.size() > 16) {
                error_at(s, element_ptr, "includes nested deeper than 16 levels");
                continue;
            }
            std::string text;
            if (std::string why = read_file_text(full, text); !why.empty()) {
                error_at(s, element_ptr,
                         "cannot read included file " + quote_text(full.generic_string()) + ": " + why);
                continue;
            }
            const Source* included = parse_source(text, label, full.parent_path(), &s, element_ptr);
            if (included == nullptr) continue;
            if (!check_object(*included, included->document.root, "", "include_file", "an included file"))
                continue;
            include_stack_.push_back(label);
            read_contents(*included, included->document.root, false);
            include_stack_.pop_back();
        }
    }

    // ---- geometry ----

    void read_geometry(const Source& s, const Json& v, const std::string& ptr) {
        if (!v.is_object()) {
            error_at(s, ptr, "expected a geometry (an object), found " + describe(v));
            return;
        }
        Origin origin{&s, ptr, true};
        Geometry g;
        if (!v.contains("name")) {
            error_at(s, ptr, "a geometry needs \"name\"");
            origin.valid = false;
        } else if (auto name = read_name(s, v["name"], ptr + "/name", "the geometry name")) {
            g.name = *name;
        } else {
            origin.valid = false;
        }
        bool is_aabbs = v.contains("boxes");
        if (v.contains("type")) {
            if (auto type = read_enum(s, v["type"], ptr + "/type", "geometry type", geometry_type_names))
                is_aabbs = *type == 1;
            else
                origin.valid = false;
        }
        const char* kind = is_aabbs ? "aabb_geometry" : "triangle_geometry";
        check_object(s, v, ptr, kind, is_aabbs ? "an AABB geometry" : "a triangle geometry");
        if (v.contains("flags")) {
            if (auto bits =
                    read_flag_bits(s, v["flags"], ptr + "/flags", "geometry flag", geometry_flag_names))
                g.flags = *bits;
            else
                origin.valid = false;
        }
        const bool ok = is_aabbs ? read_aabb_geometry(s, v, ptr, g) : read_triangle_geometry(s, v, ptr, g);
        if (!ok) origin.valid = false;
        if (origin.valid) check_geometry(origin, v, g);
        if (g.name.empty()) return;  // no name: nothing can refer to it
        case_.geometries.push_back(std::move(g));
        geometry_origins_.push_back(origin);
    }

    bool read_triangle_geometry(const Source& s, const Json& v, const std::string& ptr, Geometry& g) {
        TriangleGeometry t;
        bool ok = true;
        int sources = 0;
        for (const char* key : {"positions", "generator", "mesh"}) {
            if (!v.contains(key)) continue;
            if (++sources == 2) {
                error_at_key(
                    s, json::child_pointer(ptr, key),
                    "a triangle geometry takes exactly one of \"positions\", \"generator\" and \"mesh\"");
                ok = false;
            }
        }
        if (sources == 0) {
            error_at(s, ptr, "a triangle geometry needs one of \"positions\", \"generator\" or \"mesh\"");
            return false;
        }
        if (v.contains("indices") && !v.contains("positions")) {
            error_at_key(s, ptr + "/indices", "\"indices\" go with inline \"positions\"");
            ok = false;
        }
        bool explicit_index_type = false;
        if (v.contains("index_type")) {
            if (auto it =
                    read_enum(s, v["index_type"], ptr + "/index_type", "index type", index_type_names)) {
                t.index_type = static_cast<IndexType>(*it);
                explicit_index_type = true;
            } else {
                ok = false;
            }
        }
        if (v.contains("positions")) {
            InlineTriangles inline_data;
            if (!read_positions(s, v["positions"], ptr + "/positions", inline_data.positions)) ok = false;
            if (v.contains("indices")) {
                const Json& iv = v["indices"];
                if (!iv.is_array()) {
                    error_at(s, ptr + "/indices",
                             "expected indices (an array of integers), found " + describe(iv));
                    ok = false;
                } else {
                    for (std::size_t i = 0; i < iv.size(); ++i) {
                        if (auto index =
                                read_u32(s, iv[i], json::child_pointer(ptr + "/indices", i), "an index"))
                            inline_data.indices.push_back(*index);
                        else
                            ok = false;
                    }
                }
                if (explicit_index_type && t.index_type == IndexType::none) {
                    error_at(s, ptr + "/index_type", "index_type \"none\" cannot be used with \"indices\"");
                    ok = false;
                }
            } else if (!explicit_index_type) {
                t.index_type = IndexType::none;
            } else if (t.index_type != IndexType::none) {
                error_at(s, ptr + "/index_type",
                         "index_type " + quote_text(v["index_type"].get<std::string>()) +
                             " needs \"indices\" (inline positions without indices are index_type \"none\")");
                ok = false;
            }
            t.source = std::move(inline_data);
        } else if (v.contains("generator")) {
            if (auto call = read_generator(s, v["generator"], ptr + "/generator", GeneratorUse::triangles))
                t.source = std::move(*call);
            else
                ok = false;
        } else if (v.contains("mesh")) {
            if (auto mesh = read_mesh(s, v["mesh"], ptr + "/mesh"))
                t.source = std::move(*mesh);
            else
                ok = false;
        }
        if (v.contains("vertex_format")) {
            if (auto f = read_enum(s, v["vertex_format"], ptr + "/vertex_format", "vertex format",
                                   vertex_format_names))
                t.vertex_format = static_cast<VertexFormat>(*f);
            else
                ok = false;
        }
        if (v.contains("vertex_stride")) {
            if (auto stride = read_u32(s, v["vertex_stride"], ptr + "/vertex_stride", "vertex_stride"))
                t.vertex_stride = *stride;
            else
                ok = false;
        }
        if (v.contains("transform")) {
            if (auto m = read_transform(s, v["transform"], ptr + "/transform", false))
                t.transform = *m;
            else
                ok = false;
        }
        if (v.contains("order")) {
            if (auto o = read_enum(s, v["order"], ptr + "/order", "primitive order", order_names))
                t.order = static_cast<PrimitiveOrder>(*o);
            else
                ok = false;
        }
        if (v.contains("order_seed")) {
            if (auto seed = read_uint(s, v["order_seed"], ptr + "/order_seed", "order_seed", 0,
                                      std::numeric_limits<uint64_t>::max()))
                t.order_seed = *seed;
            else
                ok = false;
        }
        if (v.contains("range") && !read_range(s, v["range"], ptr + "/range", false, g.range)) ok = false;
        g.data = std::move(t);
        return ok;
    }

    bool read_positions(const Source& s, const Json& v, const std::string& ptr, std::vector<Vec3>& out) {
        if (!v.is_array()) {
            error_at(s, ptr, "expected positions (an array of [x, y, z]), found " + describe(v));
            return false;
        }
        bool ok = true;
        out.reserve(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (auto p =
                    read_float_array<3>(s, v[i], json::child_pointer(ptr, i), "a position [x, y, z]", true))
                out.push_back(*p);
            else
                ok = false;
        }
        return ok;
    }

    std::optional<MeshFile> read_mesh(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "mesh", "a mesh reference")) return std::nullopt;
        MeshFile mesh;
        if (!v.contains("path")) {
            error_at(s, ptr, "a mesh reference needs \"path\"");
            return std::nullopt;
        }
        auto path = read_string(s, v["path"], ptr + "/path", "the mesh file path");
        if (!path) return std::nullopt;
        if (path->empty()) {
            error_at(s, ptr + "/path", "the mesh file path must not be empty");
            return std::nullopt;
        }
        // Paths are stored relative to the case file's folder, so one written in an included
        // file keeps pointing at the same file.
        fs::path resolved(*path);
        if (resolved.is_relative() && !sources_.empty() && &s != sources_.front().get()) {
            resolved = ((s.dir / resolved).lexically_normal()).lexically_relative(sources_.front()->dir);
        }
        mesh.path = resolved.generic_string();
        if (v.contains("mesh")) {
            auto name = read_string(s, v["mesh"], ptr + "/mesh", "the mesh name in the file");
            if (!name) return std::nullopt;
            mesh.mesh_name = *name;
        }
        return mesh;
    }

    bool read_range(const Source& s, const Json& v, const std::string& ptr, bool is_aabbs, RangeInfo& range) {
        if (!check_object(s, v, ptr, is_aabbs ? "aabb_range" : "triangle_range", "a build range"))
            return false;
        bool ok = true;
        if (v.contains("primitive_count")) {
            if (auto c = read_u32(s, v["primitive_count"], ptr + "/primitive_count", "primitive_count"))
                range.primitive_count = *c;
            else
                ok = false;
        }
        if (v.contains("primitive_offset")) {
            if (auto o = read_u32(s, v["primitive_offset"], ptr + "/primitive_offset", "primitive_offset"))
                range.primitive_offset = *o;
            else
                ok = false;
        }
        if (!is_aabbs && v.contains("first_vertex")) {
            if (auto f = read_u32(s, v["first_vertex"], ptr + "/first_vertex", "first_vertex"))
                range.first_vertex = *f;
            else
                ok = false;
        }
        if (!is_aabbs && v.contains("transform_offset")) {
            if (auto o = read_u32(s, v["transform_offset"], ptr + "/transform_offset", "transform_offset"))
                range.transform_offset = *o;
            else
                ok = false;
        }
        return ok;
    }

    bool read_aabb_geometry(const Source& s, const Json& v, const std::string& ptr, Geometry& g) {
        AabbGeometry a;
        bool ok = true;
        if (v.contains("boxes") && v.contains("generator")) {
            error_at_key(s, ptr + "/generator",
                         "an AABB geometry takes exactly one of \"boxes\" and \"generator\"");
            ok = false;
        } else if (!v.contains("boxes") && !v.contains("generator")) {
            error_at(s, ptr, "an AABB geometry needs \"boxes\" or \"generator\"");
            return false;
        }
        if (v.contains("boxes")) {
            const Json& bv = v["boxes"];
            std::vector<Aabb> boxes;
            if (!bv.is_array()) {
                error_at(s, ptr + "/boxes",
                         "expected boxes (an array of [minX, minY, minZ, maxX, maxY, maxZ]), found " +
                             describe(bv));
                ok = false;
            } else {
                for (std::size_t i = 0; i < bv.size(); ++i) {
                    if (auto b = read_float_array<6>(s, bv[i], json::child_pointer(ptr + "/boxes", i),
                                                     "a box [minX, minY, minZ, maxX, maxY, maxZ]", true))
                        boxes.push_back(Aabb{*b});
                    else
                        ok = false;
                }
            }
            a.source = std::move(boxes);
        } else if (v.contains("generator")) {
            if (auto call = read_generator(s, v["generator"], ptr + "/generator", GeneratorUse::aabbs))
                a.source = std::move(*call);
            else
                ok = false;
        }
        if (v.contains("shape")) {
            if (auto shape = read_enum(s, v["shape"], ptr + "/shape", "AABB shape", shape_names))
                a.shape = static_cast<AabbShape>(*shape);
            else
                ok = false;
        }
        if (v.contains("stride")) {
            if (auto stride = read_u32(s, v["stride"], ptr + "/stride", "stride"))
                a.stride = *stride;
            else
                ok = false;
        }
        if (v.contains("range") && !read_range(s, v["range"], ptr + "/range", true, g.range)) ok = false;
        g.data = std::move(a);
        return ok;
    }

    // Per-geometry rules that need no other part of the case.
    void check_geometry(const Origin& o, const Json& v, const Geometry& g) {
        const RangeInfo& r = g.range;
        if (const auto* a = std::get_if<AabbGeometry>(&g.data)) {
            if (a->stride < 24 || a->stride % 8 != 0)
                error_at(o, "/stride",
                         "stride must be a multiple of 8 and at least 24 (the size of VkAabbPositionsKHR), "
                         "found " +
                             std::to_string(a->stride));
            if (r.primitive_offset % 8 != 0)
                error_at(o, "/range/primitive_offset",
                         "primitive_offset of AABB geometry must be a multiple of 8, found " +
                             std::to_string(r.primitive_offset));
            if (const auto* boxes = std::get_if<std::vector<Aabb>>(&a->source)) {
                static constexpr const char* axis[] = {"x", "y", "z"};
                for (std::size_t i = 0; i < boxes->size(); ++i) {
                    const auto& b = (*boxes)[i].min_max;
                    if (std::isnan(b[0])) continue;  // inactive
                    const std::string box_ptr = "/boxes/" + std::to_string(i);
                    bool has_nan = false;
                    for (std::size_t k = 1; k < 6; ++k)
                        if (std::isnan(b[k])) {
                            error_at(
                                o, box_ptr + "/" + std::to_string(k),
                                "NaN is only allowed as minX (it makes the box inactive); with minX not NaN "
                                "a NaN component is undefined");
                            has_nan = true;
                        }
                    if (has_nan) continue;
                    for (int k = 0; k < 3; ++k)
                        if (b[static_cast<std::size_t>(k)] > b[static_cast<std::size_t>(k + 3)])
                            error_at(o, box_ptr,
                                     std::string("inverted box: min ") + axis[k] + " " +
                                         format_number(b[static_cast<std::size_t>(k)]) + " > max " + axis[k] +
                                         " " + format_number(b[static_cast<std::size_t>(k + 3)]));
                }
                if (a->stride >= 24 && a->stride % 8 == 0 && r.primitive_offset % 8 == 0) {
                    const uint64_t available = uint64_t{a->stride} * boxes->size();
                    const uint64_t count = r.primitive_count.value_or(
                        r.primitive_offset <= available ? (available - r.primitive_offset) / a->stride : 0);
                    if (r.primitive_offset > available ||
                        uint64_t{r.primitive_offset} + uint64_t{a->stride} * count > available)
                        error_at(o, "/range",
                                 "the range reads " + std::to_string(count) + " boxes from byte " +
                                     std::to_string(r.primitive_offset) + " but the data holds " +
                                     std::to_string(boxes->size()) + " boxes of stride " +
                                     std::to_string(a->stride));
                }
            }
            return;
        }
        const auto& t = std::get<TriangleGeometry>(g.data);
        const VertexFormatInfo& format = vertex_format_info(t.vertex_format);
        const bool indexed = t.index_type != IndexType::none;
        const uint32_t index_size = t.index_type == IndexType::uint16 ? 2 : 4;
        bool layout_ok = true;
        if (t.vertex_stride != 0) {
            if (t.vertex_stride < format.size) {
                error_at(o, "/vertex_stride",
                         "vertex_stride " + std::to_string(t.vertex_stride) + " is smaller than the " +
                             std::to_string(format.size) + " bytes of " + std::string(format.name));
                layout_ok = false;
            } else if (t.vertex_stride % format.component_size != 0) {
                error_at(o, "/vertex_stride",
                         "vertex_stride " + std::to_string(t.vertex_stride) + " must be a multiple of the " +
                             std::to_string(format.component_size) + "-byte component size of " +
                             std::string(format.name));
                layout_ok = false;
            }
        }
        const uint32_t alignment = indexed ? index_size : format.component_size;
        if (r.primitive_offset % alignment != 0) {
            error_at(o, "/range/primitive_offset",
                     "primitive_offset " + std::to_string(r.primitive_offset) + " must be a multiple of " +
                         std::to_string(alignment) +
                         (indexed ? " (the index size)"
                                  : " (the vertex component size; the geometry is not indexed)"));
            layout_ok = false;
        }
        if (r.transform_offset % 16 != 0) {
            error_at(
                o, "/range/transform_offset",
                "transform_offset must be a multiple of 16, found " + std::to_string(r.transform_offset));
            layout_ok = false;
        }
        if (r.transform_offset != 0 && !t.transform) {
            error_at(o, "/range/transform_offset",
                     "transform_offset is set but the geometry has no \"transform\"");
            layout_ok = false;
        }
        if (t.transform) {
            if (auto problem = transform_problem(*t.transform); !problem.empty())
                error_at(o, "/transform", "the geometry transform " + problem);
        }
        const auto* data = std::get_if<InlineTriangles>(&t.source);
        if (data == nullptr) return;
        const uint64_t vertex_count = data->positions.size();
        for (std::size_t i = 0; i < data->positions.size(); ++i) {
            const auto& p = data->positions[i];
            if (!std::isnan(p[0]) && (std::isnan(p[1]) || std::isnan(p[2])))
                error_at(o, "/positions/" + std::to_string(i) + (std::isnan(p[1]) ? "/1" : "/2"),
                         "NaN in y or z of a vertex whose x is not NaN is undefined (only x = NaN makes a "
                         "primitive inactive)");
        }
        if (indexed) {
            const uint64_t limit = t.index_type == IndexType::uint16 ? 0xFFFF : 0xFFFFFFFFu;
            for (std::size_t i = 0; i < data->indices.size(); ++i) {
                const uint64_t index = data->indices[i];
                const std::string index_ptr = "/indices/" + std::to_string(i);
                if (index > limit) {
                    error_at(o, index_ptr,
                             "index " + std::to_string(index) + " does not fit index_type uint16");
                } else if (index + r.first_vertex >= vertex_count) {
                    error_at(o, index_ptr,
                             "index " + std::to_string(index) +
                                 (r.first_vertex ? " + first_vertex " + std::to_string(r.first_vertex) : "") +
                                 " is past the " + std::to_string(vertex_count) + " vertices");
                }
            }
            if (!layout_ok) return;
            const uint64_t first_index = r.primitive_offset / index_size;
            const uint64_t available =
                data->indices.size() > first_index ? data->indices.size() - first_index : 0;
            if (!r.primitive_count && available % 3 != 0) {
                error_at(
                    o, "/indices",
                    std::to_string(available) + " indices" +
                        (first_index ? " after primitive_offset" : std::string()) +
                        " are not a whole number of triangles (give range.primitive_count to use fewer)");
                return;
            }
            const uint64_t count = r.primitive_count.value_or(available / 3);
            if (first_index > data->indices.size() || 3 * count > available)
                error_at(o, "/range",
                         "the range reads " + std::to_string(3 * count) + " indices from index " +
                             std::to_string(first_index) + " but there are " +
                             std::to_string(data->indices.size()));
        } else {
            if (!layout_ok) return;
            const uint64_t stride = t.vertex_stride ? t.vertex_stride : format.size;
            const uint64_t available = stride * vertex_count;
            const uint64_t start = uint64_t{r.primitive_offset} + stride * r.first_vertex;
            const uint64_t remaining_vertices = start <= available ? (available - start) / stride : 0;
            if (!r.primitive_count && remaining_vertices % 3 != 0) {
                error_at(o, "/positions",
                         std::to_string(remaining_vertices) +
                             " vertices (not indexed) are not a whole number of triangles (give "
                             "range.primitive_count to use fewer)");
                return;
            }
            const uint64_t count = r.primitive_count.value_or(remaining_vertices / 3);
            if (start > available || start + stride * 3 * count > available)
                error_at(o, "/range",
                         "the range reads " + std::to_string(3 * count) + " vertices from byte " +
                             std::to_string(start) + " but the " + std::to_string(vertex_count) +
                             " positions end at byte " + std::to_string(available));
        }
        (void)v;
    }

    // ---- BLAS ----

    void read_blas(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "blas", "a BLAS")) return;
        Origin origin{&s, ptr, true};
        Blas b;
        if (!v.contains("name")) {
            error_at(s, ptr, "a BLAS needs \"name\"");
            return;
        }
        if (auto name = read_name(s, v["name"], ptr + "/name", "the BLAS name"))
            b.name = *name;
        else
            return;
        if (!v.contains("geometries")) {
            error_at(s, ptr, "a BLAS needs \"geometries\" (names of geometries, in build order)");
            origin.valid = false;
        } else {
            const Json& gv = v["geometries"];
            if (!gv.is_array()) {
                error_at(s, ptr + "/geometries",
                         "expected geometries (an array of geometry names), found " + describe(gv));
                origin.valid = false;
            } else {
                for (std::size_t i = 0; i < gv.size(); ++i) {
                    if (auto name = read_name(s, gv[i], json::child_pointer(ptr + "/geometries", i),
                                              "a geometry name"))
                        b.geometries.push_back(*name);
                    else
                        origin.valid = false;
                }
            }
        }
        if (v.contains("build_flags")) {
            if (auto bits =
                    read_flag_bits(s, v["build_flags"], ptr + "/build_flags", "build flag", build_flag_names))
                b.build_flags = *bits;
            else
                origin.valid = false;
        }
        if (v.contains("compact")) {
            if (auto c = read_bool(s, v["compact"], ptr + "/compact", "compact")) b.compact = *c;
        }
        if (v.contains("serialize")) {
            if (auto c = read_bool(s, v["serialize"], ptr + "/serialize", "serialize")) b.serialize = *c;
        }
        if (v.contains("updates")) {
            for_each_element(s, v["updates"], ptr + "/updates", "updates (an array of update steps)",
                             [&](const Json& step_v, const std::string& step_ptr) {
                                 if (!check_object(s, step_v, step_ptr, "update_step", "an update step")) {
                                     origin.valid = false;
                                     return;
                                 }
                                 UpdateStep step;
                                 if (!step_v.contains("geometries")) {
                                     error_at(s, step_ptr, "an update step needs \"geometries\"");
                                     origin.valid = false;
                                 } else {
                                     for_each_element(s, step_v["geometries"], step_ptr + "/geometries",
                                                      "geometries (an array of geometry updates)",
                                                      [&](const Json& u, const std::string& u_ptr) {
                                                          if (auto update = read_geometry_update(s, u, u_ptr))
                                                              step.geometries.push_back(std::move(*update));
                                                          else
                                                              origin.valid = false;
                                                      });
                                 }
                                 b.updates.push_back(std::move(step));
                             });
        }
        check_build_flags(origin, "/build_flags", b.build_flags);
        if (b.compact && !(b.build_flags & build_flag::allow_compaction))
            error_at(origin, "/compact", "compact needs the build flag \"allow_compaction\"");
        if (!b.updates.empty() && !(b.build_flags & build_flag::allow_update))
            error_at(origin, "/updates",
                     "updates need the build flag \"allow_update\" "
                     "(VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03667)");
        case_.blases.push_back(std::move(b));
        blas_origins_.push_back(origin);
    }

    void check_build_flags(const Origin& origin, std::string_view sub, uint32_t bits) {
        if ((bits & build_flag::prefer_fast_trace) && (bits & build_flag::prefer_fast_build))
            error_at(origin, sub,
                     "build flags \"prefer_fast_trace\" and \"prefer_fast_build\" must not be used together");
    }

    std::optional<GeometryUpdate> read_geometry_update(const Source& s, const Json& v,
                                                       const std::string& ptr) {
        if (!check_object(s, v, ptr, "geometry_update", "a geometry update")) return std::nullopt;
        GeometryUpdate update;
        bool ok = true;
        if (!v.contains("geometry")) {
            error_at(s, ptr, "a geometry update needs \"geometry\" (the name of a geometry of the BLAS)");
            ok = false;
        } else if (auto name = read_name(s, v["geometry"], ptr + "/geometry", "the geometry name")) {
            update.geometry = *name;
        } else {
            ok = false;
        }
        const bool has_positions = v.contains("positions"), has_deform = v.contains("deform");
        if (has_positions == has_deform) {
            error_at(s, ptr, "a geometry update takes exactly one of \"positions\" and \"deform\"");
            return std::nullopt;
        }
        if (has_positions) {
            std::vector<Vec3> positions;
            if (!read_positions(s, v["positions"], ptr + "/positions", positions)) ok = false;
            update.change = std::move(positions);
        } else if (auto call = read_generator(s, v["deform"], ptr + "/deform", GeneratorUse::deformation)) {
            update.change = std::move(*call);
        } else {
            ok = false;
        }
        if (!ok) return std::nullopt;
        return update;
    }

    // ---- TLAS ----

    bool read_instance_fields(const Source& s, const Json& v, const std::string& ptr, Instance& instance,
                              bool& blas_given) {
        bool ok = true;
        if (v.contains("transform")) {
            if (auto m = read_transform(s, v["transform"], ptr + "/transform", true))
                instance.transform = *m;
            else
                ok = false;
        }
        if (v.contains("custom_index")) {
            if (auto x = read_u32(s, v["custom_index"], ptr + "/custom_index", "custom_index", 0,
                                  (1u << 24) - 1, "24 bits"))
                instance.custom_index = *x;
            else
                ok = false;
        }
        if (v.contains("mask")) {
            if (auto x = read_u32(s, v["mask"], ptr + "/mask", "mask", 0, 255, "8 bits"))
                instance.mask = *x;
            else
                ok = false;
        }
        if (v.contains("sbt_offset")) {
            if (auto x = read_u32(s, v["sbt_offset"], ptr + "/sbt_offset", "sbt_offset", 0, (1u << 24) - 1,
                                  "24 bits"))
                instance.sbt_offset = *x;
            else
                ok = false;
        }
        if (v.contains("flags")) {
            if (auto bits =
                    read_flag_bits(s, v["flags"], ptr + "/flags", "instance flag", instance_flag_names))
                instance.flags = *bits;
            else
                ok = false;
        }
        blas_given = v.contains("blas");
        if (blas_given) {
            if (v["blas"].is_null())
                instance.blas = std::nullopt;
            else if (auto name = read_name(s, v["blas"], ptr + "/blas", "the BLAS name (or null)"))
                instance.blas = *name;
            else
                ok = false;
        }
        if ((instance.flags & instance_flag::force_opaque) &&
            (instance.flags & instance_flag::force_no_opaque)) {
            error_at(s, ptr + "/flags",
                     "instance flags \"force_opaque\" and \"force_no_opaque\" must not be used together");
            ok = false;
        }
        if (auto problem = transform_problem(instance.transform);
            !problem.empty() && v.contains("transform")) {
            error_at(s, ptr + "/transform", "the instance transform " + problem);
            ok = false;
        }
        return ok;
    }

    void read_instance(const Source& s, const Json& v, const std::string& ptr) {
        if (!v.is_object()) {
            error_at(s, ptr, "expected an instance (an object), found " + describe(v));
            return;
        }
        Origin origin{&s, ptr, true};
        bool blas_given = false;
        if (v.contains("generator")) {
            check_object(s, v, ptr, "instance_generator", "an instance generator");
            InstanceGenerator generator;
            if (auto call = read_generator(s, v["generator"], ptr + "/generator", GeneratorUse::instances))
                generator.call = std::move(*call);
            else
                origin.valid = false;
            if (!read_instance_fields(s, v, ptr, generator.prototype, blas_given)) origin.valid = false;
            case_.tlas.instances.emplace_back(std::move(generator));
        } else {
            check_object(s, v, ptr, "instance", "an instance");
            Instance instance;
            if (!read_instance_fields(s, v, ptr, instance, blas_given)) origin.valid = false;
            case_.tlas.instances.emplace_back(std::move(instance));
        }
        instance_origins_.push_back(origin);
        instance_blas_given_.push_back(blas_given);
    }

    void read_tlas_rest(const Source& s, const Json& v, const std::string& ptr) {
        tlas_origin_ = Origin{&s, ptr, true};
        if (v.contains("build_flags")) {
            if (auto bits =
                    read_flag_bits(s, v["build_flags"], ptr + "/build_flags", "build flag", build_flag_names))
                case_.tlas.build_flags = *bits;
        }
        check_build_flags(*tlas_origin_, "/build_flags", case_.tlas.build_flags);
        if (v.contains("frames")) {
            for_each_element(
                s, v["frames"], ptr + "/frames", "frames (an array of {\"motion\": generator})",
                [&](const Json& f, const std::string& f_ptr) {
                    if (!check_object(s, f, f_ptr, "frame", "a TLAS frame")) return;
                    if (!f.contains("motion")) {
                        error_at(s, f_ptr, "a TLAS frame needs \"motion\" (a motion generator)");
                        return;
                    }
                    if (auto call = read_generator(s, f["motion"], f_ptr + "/motion", GeneratorUse::motion))
                        case_.tlas.frames.push_back(TlasFrame{std::move(*call)});
                });
        }
        if (v.contains("frames_as_update")) {
            if (auto b = read_bool(s, v["frames_as_update"], ptr + "/frames_as_update", "frames_as_update"))
                case_.tlas.frames_as_update = *b;
        }
        if (case_.tlas.frames_as_update && !(case_.tlas.build_flags & build_flag::allow_update))
            error_at(s, ptr + "/frames_as_update",
                     "frames_as_update needs the TLAS build flag \"allow_update\"");
    }

    // ---- rays ----

    void read_ray_batch(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "ray_batch", "a ray batch")) return;
        Origin origin{&s, ptr, true};
        RayBatch batch;
        if (v.contains("name")) {
            if (auto name = read_name(s, v["name"], ptr + "/name", "the ray batch name"))
                batch.name = *name;
            else
                origin.valid = false;
        } else {
            batch.name = "batch" + std::to_string(case_.ray_batches.size());
        }
        std::optional<float> batch_tmin, batch_tmax;
        if (v.contains("tmin")) batch_tmin = read_float(s, v["tmin"], ptr + "/tmin", "tmin", true);
        if (v.contains("tmax")) batch_tmax = read_float(s, v["tmax"], ptr + "/tmax", "tmax", true);
        const bool has_rays = v.contains("rays"), has_generator = v.contains("generator");
        if (has_rays == has_generator) {
            error_at(s, ptr, "a ray batch takes exactly one of \"rays\" and \"generator\"");
            origin.valid = false;
        } else if (has_rays) {
            std::vector<Ray> rays;
            for_each_element(s, v["rays"], ptr + "/rays", "rays (an array of ray objects)",
                             [&](const Json& r, const std::string& r_ptr) {
                                 if (auto ray = read_ray(s, r, r_ptr, batch_tmin, batch_tmax))
                                     rays.push_back(*ray);
                                 else
                                     origin.valid = false;
                             });
            batch.rays = std::move(rays);
        } else {
            if (auto call = read_generator(s, v["generator"], ptr + "/generator", GeneratorUse::rays)) {
                batch.rays = std::move(*call);
                batch.tmin = batch_tmin;
                batch.tmax = batch_tmax;
                const float tmin = batch_tmin.value_or(0.0f);
                if (batch_tmin && !(*batch_tmin >= 0))
                    error_at(s, ptr + "/tmin",
                             "tmin must be non-negative and not NaN, found " + format_number(*batch_tmin));
                if (batch_tmax && (std::isnan(*batch_tmax) || *batch_tmax < tmin))
                    error_at(s, ptr + "/tmax",
                             "tmax must not be less than tmin " + format_number(tmin) + " nor NaN, found " +
                                 format_number(*batch_tmax));
            } else {
                origin.valid = false;
            }
        }
        if (v.contains("flags")) {
            if (auto bits = read_flag_bits(s, v["flags"], ptr + "/flags", "ray flag", ray_flag_names))
                batch.flags = *bits;
        }
        if (v.contains("cull_mask"))
            if (auto x = read_u32(s, v["cull_mask"], ptr + "/cull_mask", "cull_mask", 0, 255, "8 bits"))
                batch.cull_mask = *x;
        if (v.contains("sbt_offset"))
            if (auto x = read_u32(s, v["sbt_offset"], ptr + "/sbt_offset", "sbt_offset", 0, 15,
                                  "GLSL uses only its 4 low bits"))
                batch.sbt_offset = *x;
        if (v.contains("sbt_stride"))
            if (auto x = read_u32(s, v["sbt_stride"], ptr + "/sbt_stride", "sbt_stride", 0, 15,
                                  "GLSL uses only its 4 low bits"))
                batch.sbt_stride = *x;
        if (v.contains("miss_index"))
            if (auto x = read_u32(s, v["miss_index"], ptr + "/miss_index", "miss_index", 0, 0xFFFF,
                                  "GLSL uses only its 16 low bits"))
                batch.miss_index = *x;
        if (v.contains("pipeline_flags")) {
            if (auto bits = read_flag_bits(s, v["pipeline_flags"], ptr + "/pipeline_flags", "pipeline flag",
                                           pipeline_flag_names))
                batch.pipeline_flags = *bits;
        }
        check_ray_flags(origin, batch);
        case_.ray_batches.push_back(std::move(batch));
        batch_origins_.push_back(origin);
    }

    void check_ray_flags(const Origin& o, const RayBatch& b) {
        const auto count = [&](std::initializer_list<uint32_t> bits) {
            int n = 0;
            for (auto bit : bits) n += (b.flags & bit) ? 1 : 0;
            return n;
        };
        using namespace ray_flag;
        if (count({opaque, no_opaque, cull_opaque, cull_no_opaque}) > 1)
            error_at(
                o, "/flags",
                "at most one of the ray flags opaque, no_opaque, cull_opaque and cull_no_opaque may be set "
                "(VUID-RuntimeSpirv-OpTraceRayKHR-06893)");
        if ((b.flags & skip_triangles) && (b.flags & skip_aabbs))
            error_at(o, "/flags",
                     "the ray flags skip_triangles and skip_aabbs must not be used together "
                     "(VUID-RuntimeSpirv-OpTraceRayKHR-06552)");
        if (count({skip_triangles, cull_back_facing_triangles, cull_front_facing_triangles}) > 1)
            error_at(o, "/flags",
                     "at most one of the ray flags skip_triangles, cull_back_facing_triangles and "
                     "cull_front_facing_triangles may be set (VUID-RuntimeSpirv-OpTraceRayKHR-06892)");
        if ((b.flags & skip_triangles) && (b.pipeline_flags & pipeline_flag::skip_aabbs))
            error_at(o, "/pipeline_flags",
                     "the ray flag skip_triangles must not be used with the pipeline flag skip_aabbs "
                     "(VUID-RuntimeSpirv-OpTraceRayKHR-06553)");
        if ((b.flags & skip_aabbs) && (b.pipeline_flags & pipeline_flag::skip_triangles))
            error_at(o, "/pipeline_flags",
                     "the ray flag skip_aabbs must not be used with the pipeline flag skip_triangles "
                     "(VUID-RuntimeSpirv-OpTraceRayKHR-06554)");
    }

    std::optional<Ray> read_ray(const Source& s, const Json& v, const std::string& ptr,
                                std::optional<float> default_tmin, std::optional<float> default_tmax) {
        if (!check_object(s, v, ptr, "ray", "a ray")) return std::nullopt;
        Ray ray;
        if (default_tmin) ray.tmin = *default_tmin;
        if (default_tmax) ray.tmax = *default_tmax;
        bool ok = true;
        if (v.contains("origin")) {
            if (auto p = read_float_array<3>(s, v["origin"], ptr + "/origin", "origin [x, y, z]", true))
                ray.origin = *p;
            else
                ok = false;
        }
        if (v.contains("direction")) {
            if (auto d =
                    read_float_array<3>(s, v["direction"], ptr + "/direction", "direction [x, y, z]", true))
                ray.direction = *d;
            else
                ok = false;
        }
        if (v.contains("tmin")) {
            if (auto x = read_float(s, v["tmin"], ptr + "/tmin", "tmin", true))
                ray.tmin = *x;
            else
                ok = false;
        }
        if (v.contains("tmax")) {
            if (auto x = read_float(s, v["tmax"], ptr + "/tmax", "tmax", true))
                ray.tmax = *x;
            else
                ok = false;
        }
        if (!ok) return std::nullopt;
        for (const char* part : {"origin", "direction"}) {
            const Vec3& vec = part[0] == 'o' ? ray.origin : ray.direction;
            for (std::size_t i = 0; i < 3; ++i)
                if (!std::isfinite(vec[i])) {
                    error_at(
                        s, ptr + "/" + part + "/" + std::to_string(i),
                        std::string("ray ") + part + " component " + std::to_string(i) + " is " +
                            format_number(vec[i]) +
                            "; origin and direction must be finite (VUID-RuntimeSpirv-OpTraceRayKHR-06355)");
                    ok = false;
                }
        }
        if (ok && ray.direction[0] == 0 && ray.direction[1] == 0 && ray.direction[2] == 0) {
            error_at(s, ptr + "/direction", "the ray direction is zero; traversal is undefined for it");
            ok = false;
        }
        const std::string tmin_ptr = v.contains("tmin") ? ptr + "/tmin" : ptr;
        const std::string tmax_ptr = v.contains("tmax") ? ptr + "/tmax" : ptr;
        if (!(ray.tmin >= 0)) {
            error_at(s, tmin_ptr,
                     "tmin must be non-negative and not NaN, found " + format_number(ray.tmin) +
                         " (VUID-RuntimeSpirv-OpTraceRayKHR-06356)");
            ok = false;
        } else if (std::isnan(ray.tmax) || ray.tmax < ray.tmin) {
            error_at(s, tmax_ptr,
                     "tmax " + format_number(ray.tmax) + " must not be less than tmin " +
                         format_number(ray.tmin) + " nor NaN (VUID-RuntimeSpirv-OpTraceRayKHR-06357)");
            ok = false;
        }
        if (!ok) return std::nullopt;
        return ray;
    }

    // ---- SBT and check ----

    void read_sbt(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "sbt", "the shader binding table")) return;
        sbt_origin_ = Origin{&s, ptr, true};
        if (v.contains("hit_groups")) {
            case_.sbt.hit_groups.clear();
            for_each_element(
                s, v["hit_groups"], ptr + "/hit_groups", "hit_groups (an array of hit group objects)",
                [&](const Json& h, const std::string& h_ptr) {
                    HitGroup group;
                    if (check_object(s, h, h_ptr, "hit_group", "a hit group")) {
                        if (h.contains("closest_hit"))
                            if (auto b =
                                    read_bool(s, h["closest_hit"], h_ptr + "/closest_hit", "closest_hit"))
                                group.closest_hit = *b;
                        if (h.contains("any_hit"))
                            if (auto b = read_bool(s, h["any_hit"], h_ptr + "/any_hit", "any_hit"))
                                group.any_hit = *b;
                        if (h.contains("intersection"))
                            if (auto b =
                                    read_bool(s, h["intersection"], h_ptr + "/intersection", "intersection"))
                                group.intersection = *b;
                        if (h.contains("any_hit_action")) {
                            if (auto a = read_enum(s, h["any_hit_action"], h_ptr + "/any_hit_action",
                                                   "any-hit action", any_hit_action_names))
                                group.any_hit_action = static_cast<AnyHitAction>(*a);
                            if (!group.any_hit)
                                error_at(s, h_ptr + "/any_hit_action",
                                         "any_hit_action needs \"any_hit\": true");
                        }
                    }
                    case_.sbt.hit_groups.push_back(group);
                });
        }
        if (v.contains("miss_shaders"))
            if (auto x = read_u32(s, v["miss_shaders"], ptr + "/miss_shaders", "miss_shaders", 1, 65536,
                                  "miss_index has 16 bits"))
                case_.sbt.miss_shaders = *x;
    }

    void read_check(const Source& s, const Json& v, const std::string& ptr) {
        if (!check_object(s, v, ptr, "check", "the check section")) return;
        Check& c = case_.check;
        if (v.contains("probes")) {
            if (auto list = read_enum_list(s, v["probes"], ptr + "/probes", "probe set", probe_names)) {
                c.probes.clear();
                for (auto p : *list) c.probes.push_back(static_cast<ProbeSet>(p));
                if (c.probes.empty()) error_at(s, ptr + "/probes", "probes must name at least one probe set");
            }
        }
        if (v.contains("apis")) {
            if (auto list = read_enum_list(s, v["apis"], ptr + "/apis", "api", api_names)) {
                c.apis.clear();
                for (auto a : *list) c.apis.push_back(static_cast<Api>(a));
                if (c.apis.empty())
                    error_at(s, ptr + "/apis", "apis must name at least one of pipeline, ray_query");
            }
        }
        if (v.contains("timed")) {
            if (auto list = read_enum_list(s, v["timed"], ptr + "/timed", "metric", metric_names))
                for (auto m : *list) c.timed.push_back(static_cast<Metric>(m));
        }
        if (v.contains("reference_sample"))
            if (auto x = read_u32(s, v["reference_sample"], ptr + "/reference_sample", "reference_sample", 1))
                c.reference_sample = *x;
        if (v.contains("tolerances")) {
            const Json& t = v["tolerances"];
            const std::string t_ptr = ptr + "/tolerances";
            if (check_object(s, t, t_ptr, "tolerances", "the tolerances")) {
                auto read_positive = [&](const char* key, double min_value,
                                         double max_value) -> std::optional<double> {
                    if (!t.contains(key)) return std::nullopt;
                    auto x = read_number(s, t[key], t_ptr + "/" + key, key, false);
                    if (!x) return std::nullopt;
                    if (*x < min_value || *x > max_value) {
                        error_at(s, t_ptr + "/" + key,
                                 std::string(key) + " must be in [" + format_number(min_value) + ", " +
                                     format_number(max_value) + "], found " + format_number(*x));
                        return std::nullopt;
                    }
                    return x;
                };
                c.tolerances.k_pos = read_positive("k_pos", 1, 1e6);
                c.tolerances.t_abs = read_positive("t_abs", 0, 1e30);
                c.tolerances.bary_abs = read_positive("bary_abs", 0, 1);
                if (t.contains("strict"))
                    if (auto b = read_bool(s, t["strict"], t_ptr + "/strict", "strict"))
                        c.tolerances.strict = *b;
            }
        }
    }

    // ---- after reading ----

    void apply_defaults() {
        // No BLASes anywhere: one BLAS per geometry, named after it.
        if (!saw_blases_) {
            std::set<std::string> named;
            for (std::size_t i = 0; i < case_.geometries.size(); ++i) {
                if (!named.insert(case_.geometries[i].name).second) continue;  // reported as a duplicate
                Blas b;
                b.name = case_.geometries[i].name;
                b.geometries = {case_.geometries[i].name};
                case_.blases.push_back(std::move(b));
                blas_origins_.push_back(Origin{geometry_origins_[i].source, geometry_origins_[i].pointer,
                                               geometry_origins_[i].valid});
            }
        }
        // No instances anywhere: one identity instance of each BLAS.
        if (!saw_instances_) {
            for (std::size_t i = 0; i < case_.blases.size(); ++i) {
                Instance instance;
                instance.blas = case_.blases[i].name;
                case_.tlas.instances.emplace_back(std::move(instance));
                instance_origins_.push_back(blas_origins_[i]);
                instance_origins_.back().valid = true;
                instance_blas_given_.push_back(true);
            }
        }
        // An instance without "blas" refers to the only BLAS.
        for (std::size_t i = 0; i < case_.tlas.instances.size(); ++i) {
            if (instance_blas_given_[i]) continue;
            auto& instance = std::visit(
                [](auto& item) -> Instance& {
                    if constexpr (std::is_same_v<std::decay_t<decltype(item)>, Instance>)
                        return item;
                    else
                        return item.prototype;
                },
                case_.tlas.instances[i]);
            if (case_.blases.size() == 1) {
                instance.blas = case_.blases[0].name;
            } else {
                error_at(instance_origins_[i], "",
                         "the instance needs \"blas\" (a BLAS name, or null for an inactive instance): the "
                         "case has " +
                             std::to_string(case_.blases.size()) + " BLASes");
                instance_origins_[i].valid = false;
            }
        }
    }

    const Instance& prototype_of(std::size_t i) const {
        return std::visit(
            [](const auto& item) -> const Instance& {
                if constexpr (std::is_same_v<std::decay_t<decltype(item)>, Instance>)
                    return item;
                else
                    return item.prototype;
            },
            case_.tlas.instances[i]);
    }

    void cross_check() {
        // Unique names.
        check_unique_names(case_.geometries, geometry_origins_, "geometry");
        check_unique_names(case_.blases, blas_origins_, "BLAS");
        check_unique_names(case_.ray_batches, batch_origins_, "ray batch");

        std::map<std::string, std::size_t> geometry_index, blas_index;
        for (std::size_t i = 0; i < case_.geometries.size(); ++i)
            geometry_index.emplace(case_.geometries[i].name, i);
        for (std::size_t i = 0; i < case_.blases.size(); ++i) blas_index.emplace(case_.blases[i].name, i);
        std::vector<std::string> geometry_names, blas_names;
        for (const auto& g : case_.geometries) geometry_names.push_back(g.name);
        for (const auto& b : case_.blases) blas_names.push_back(b.name);

        // BLAS geometry references, types and updates.
        std::vector<bool> blas_is_aabbs(case_.blases.size(), false), blas_ok(case_.blases.size(), true);
        for (std::size_t bi = 0; bi < case_.blases.size(); ++bi) {
            const Blas& b = case_.blases[bi];
            const Origin& o = blas_origins_[bi];
            std::optional<bool> first_type;
            for (std::size_t k = 0; k < b.geometries.size(); ++k) {
                const std::string sub = "/geometries/" + std::to_string(k);
                auto it = geometry_index.find(b.geometries[k]);
                if (it == geometry_index.end()) {
                    error_at(o, sub,
                             "no geometry is named " + quote_text(b.geometries[k]) +
                                 name_hint(b.geometries[k], geometry_names));
                    blas_ok[bi] = false;
                    continue;
                }
                const bool is_aabbs = std::holds_alternative<AabbGeometry>(case_.geometries[it->second].data);
                if (!first_type) {
                    first_type = is_aabbs;
                } else if (*first_type != is_aabbs) {
                    error_at(o, sub,
                             "geometry " + quote_text(b.geometries[k]) + " is " +
                                 (is_aabbs ? "AABBs" : "triangles") + " but the BLAS's first geometry is " +
                                 (*first_type ? "AABBs" : "triangles") + "; a BLAS holds one geometry type");
                    blas_ok[bi] = false;
                }
            }
            blas_is_aabbs[bi] = first_type.value_or(false);
            for (std::size_t step = 0; step < b.updates.size(); ++step) {
                for (std::size_t u = 0; u < b.updates[step].geometries.size(); ++u) {
                    const GeometryUpdate& update = b.updates[step].geometries[u];
                    const std::string sub =
                        "/updates/" + std::to_string(step) + "/geometries/" + std::to_string(u);
                    if (std::find(b.geometries.begin(), b.geometries.end(), update.geometry) ==
                        b.geometries.end()) {
                        error_at(o, sub + "/geometry",
                                 "geometry " + quote_text(update.geometry) + " is not a geometry of BLAS " +
                                     quote_text(b.name) + name_hint(update.geometry, b.geometries));
                        continue;
                    }
                    auto it = geometry_index.find(update.geometry);
                    if (it == geometry_index.end()) continue;
                    const Geometry& g = case_.geometries[it->second];
                    const auto* positions = std::get_if<std::vector<Vec3>>(&update.change);
                    if (positions == nullptr) continue;
                    const auto* t = std::get_if<TriangleGeometry>(&g.data);
                    if (t == nullptr) {
                        error_at(o, sub + "/positions",
                                 "geometry " + quote_text(g.name) +
                                     " is AABBs; new positions are for triangle geometry "
                                     "(use \"deform\")");
                        continue;
                    }
                    if (const auto* data = std::get_if<InlineTriangles>(&t->source);
                        data != nullptr && data->positions.size() != positions->size())
                        error_at(o, sub + "/positions",
                                 "an update must keep the vertex count: geometry " + quote_text(g.name) +
                                     " has " + std::to_string(data->positions.size()) + " positions, found " +
                                     std::to_string(positions->size()));
                }
            }
        }

        // Instance references.
        std::vector<std::optional<std::size_t>> instance_blas(case_.tlas.instances.size());
        for (std::size_t i = 0; i < case_.tlas.instances.size(); ++i) {
            if (!instance_origins_[i].valid) continue;
            const Instance& instance = prototype_of(i);
            if (!instance.blas) continue;
            auto it = blas_index.find(*instance.blas);
            if (it == blas_index.end()) {
                error_at(
                    instance_origins_[i], "/blas",
                    "no BLAS is named " + quote_text(*instance.blas) + name_hint(*instance.blas, blas_names));
                continue;
            }
            instance_blas[i] = it->second;
        }

        // Ray generator targets.
        for (std::size_t bi = 0; bi < case_.ray_batches.size(); ++bi) {
            const auto* call = std::get_if<GeneratorCall>(&case_.ray_batches[bi].rays);
            if (call == nullptr || call->target_geometry.empty()) continue;
            if (geometry_index.count(call->target_geometry) == 0)
                error_at(batch_origins_[bi], "/generator/geometry",
                         "no geometry is named " + quote_text(call->target_geometry) +
                             name_hint(call->target_geometry, geometry_names));
        }

        // Miss shaders.
        for (std::size_t bi = 0; bi < case_.ray_batches.size(); ++bi) {
            const RayBatch& batch = case_.ray_batches[bi];
            if (batch.miss_index >= case_.sbt.miss_shaders)
                error_at(batch_origins_[bi], "/miss_index",
                         "miss_index " + std::to_string(batch.miss_index) + " is beyond the " +
                             std::to_string(case_.sbt.miss_shaders) + " miss shader(s) of the sbt");
        }

        // Hit groups reached through the pipeline.
        const bool uses_pipeline = std::find(case_.check.apis.begin(), case_.check.apis.end(),
                                             Api::pipeline) != case_.check.apis.end();
        if (!uses_pipeline) return;
        const std::size_t group_count = case_.sbt.hit_groups.size();
        for (std::size_t i = 0; i < case_.tlas.instances.size(); ++i) {
            if (!instance_blas[i] || !blas_ok[*instance_blas[i]]) continue;
            const Instance& instance = prototype_of(i);
            const Blas& b = case_.blases[*instance_blas[i]];
            bool reported = false;
            for (std::size_t bi = 0; bi < case_.ray_batches.size() && !reported; ++bi) {
                const RayBatch& batch = case_.ray_batches[bi];
                for (std::size_t g = 0; g < b.geometries.size() && !reported; ++g) {
                    const uint64_t index =
                        uint64_t{instance.sbt_offset} + g * batch.sbt_stride + batch.sbt_offset;
                    const std::string context =
                        "instance " + std::to_string(i) + " (BLAS " + quote_text(b.name) +
                        ") traced by ray batch " + quote_text(batch.name) + " (sbt_offset " +
                        std::to_string(batch.sbt_offset) + ", sbt_stride " +
                        std::to_string(batch.sbt_stride) + "): geometry " + std::to_string(g);
                    if (index >= group_count) {
                        error_at(instance_origins_[i], "",
                                 context + " reaches hit group " + std::to_string(index) +
                                     ", but the sbt has " + std::to_string(group_count) + " hit group(s)");
                        reported = true;
                        continue;
                    }
                    const HitGroup& group = case_.sbt.hit_groups[index];
                    if (blas_is_aabbs[*instance_blas[i]] && !group.intersection) {
                        error_at(instance_origins_[i], "",
                                 context + " is AABB geometry and reaches hit group " +
                                     std::to_string(index) +
                                     ", which has no intersection shader (add a hit group with "
                                     "\"intersection\": true)");
                        reported = true;
                    } else if (!blas_is_aabbs[*instance_blas[i]] && group.intersection) {
                        error_at(instance_origins_[i], "",
                                 context + " is triangle geometry and reaches hit group " +
                                     std::to_string(index) + ", a procedural group (intersection: true)");
                        reported = true;
                    }
                }
            }
        }
    }

    std::string name_hint(const std::string& name, const std::vector<std::string>& names) {
        if (names.empty()) return " (there are none)";
        std::vector<std::string_view> views(names.begin(), names.end());
        return suggestion(name, views);
    }

    template <class Item>
    void check_unique_names(const std::vector<Item>& items, const std::vector<Origin>& origins,
                            std::string_view what) {
        std::map<std::string, std::size_t> first;
        for (std::size_t i = 0; i < items.size(); ++i) {
            auto [it, inserted] = first.emplace(items[i].name, i);
            if (inserted) continue;
            const Origin& earlier = origins[it->second];
            const auto position = earlier.source->document.position_of(earlier.pointer);
            error_at(origins[i], "/name",
                     "duplicate " + std::string(what) + " name " + quote_text(items[i].name) +
                         " (first defined at " + earlier.source->label + ":" + std::to_string(position.line) +
                         ":" + std::to_string(position.column) + ")");
        }
    }

    std::vector<std::unique_ptr<Source>> sources_;
    std::vector<Diagnostic> errors_;
    std::vector<std::string> include_stack_;
    Case case_;
    bool root_ok_ = true;
    bool saw_geometries_ = false, saw_blases_ = false, saw_instances_ = false;
    std::vector<Origin> geometry_origins_, blas_origins_, instance_origins_, batch_origins_;
    std::vector<bool> instance_blas_given_;
    std::optional<Origin> tlas_origin_, sbt_origin_;
};

}  // namespace

std::string read_file_text(const fs::path& path, std::string& text) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return "no such file";
    if (fs::is_directory(path, ec)) return "it is a directory";
    std::ifstream in(path, std::ios::binary);
    if (!in) return "cannot open it";
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) return "read error";
    text = buffer.str();
    return "";
}

std::string format_diagnostic(const Diagnostic& d) {
    std::string out = d.file;
    if (d.line > 0) out += ":" + std::to_string(d.line) + ":" + std::to_string(d.column);
    out += ": error: ";
    if (d.line > 0 || !d.pointer.empty()) out += (d.pointer.empty() ? "/" : d.pointer) + ": ";
    out += d.message;
    return out;
}

LoadResult load_case_text(std::string_view text, const std::string& file_label, const fs::path& base_dir) {
    try {
        Loader loader;
        return loader.load(text, file_label, base_dir);
    } catch (const std::exception& e) {
        LoadResult result;
        result.errors.push_back(
            Diagnostic{file_label, 0, 0, "", std::string("internal error while loading: ") + e.what()});
        return result;
    }
}

LoadResult load_case_file(const fs::path& path) {
    std::string text;
    try {
        if (std::string why = read_file_text(path, text); !why.empty()) {
            LoadResult result;
            result.errors.push_back(
                Diagnostic{path.generic_string(), 0, 0, "", "cannot read the case file: " + why});
            return result;
        }
        const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
        return load_case_text(text, path.generic_string(), dir);
    } catch (const std::exception& e) {
        LoadResult result;
        result.errors.push_back(Diagnostic{path.generic_string(), 0, 0, "",
                                           std::string("cannot read the case file: ") + e.what()});
        return result;
    }
}

std::span<const ObjectKeys> accepted_keys() {
    return key_table;
}

std::span<const std::string_view> generator_common_keys() {
    return generator_common_key_list;
}

bool generator_takes_target(GeneratorUse use, std::string_view kind) {
    return use == GeneratorUse::rays &&
           (kind == "at_primitives" || kind == "at_edges" || kind == "at_vertices");
}

}  // namespace asb::model
