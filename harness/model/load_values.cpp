// Values every part of a case uses: names, transforms, positions and generator calls.
#include <algorithm>
#include <cmath>
#include <limits>

#include "io/text_format.hpp"
#include "model/load_context.hpp"
#include "model/load_tables.hpp"

namespace asb::model::load {

using io::format_number;
using io::quote_text;
using io::suggestion;
using io::json::describe;

bool valid_name(std::string_view name) {
    if (name.empty() || name.size() > 128) return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
               c == '-' || c == '.';
    });
}

std::optional<std::string> read_name(const Value& v, std::string_view what) {
    auto name = v.string(what);
    if (!name) return std::nullopt;
    if (!valid_name(*name)) {
        v.fail(std::string(what) + " " + quote_text(*name) +
               " is not a valid name: use 1 to 128 letters, digits, '_', '-' or '.'");
        return std::nullopt;
    }
    return name;
}

// ---- transforms ----

namespace {

std::optional<Matrix3x4> read_transform_parts(const Value& v) {
    if (!check_object(v, "transform_parts", "a transform shorthand")) return std::nullopt;
    std::array<double, 3> translate{0, 0, 0}, degrees{0, 0, 0}, scale{1, 1, 1};
    bool ok = true;
    if (v.has("translate")) {
        if (auto t = v["translate"].floats<3>("translate", NonFinite::rejected))
            std::copy(t->begin(), t->end(), translate.begin());
        else
            ok = false;
    }
    if (v.has("rotate_degrees")) {
        if (auto r = v["rotate_degrees"].floats<3>("rotate_degrees", NonFinite::rejected))
            std::copy(r->begin(), r->end(), degrees.begin());
        else
            ok = false;
    }
    if (v.has("scale")) {
        const Value sv = v["scale"];
        if (sv.json().is_number()) {
            if (auto x = sv.float32("scale", NonFinite::rejected))
                scale = {*x, *x, *x};
            else
                ok = false;
        } else if (auto sc = sv.floats<3>("scale (a number or 3 numbers)", NonFinite::rejected)) {
            scale = {(*sc)[0], (*sc)[1], (*sc)[2]};
        } else {
            ok = false;
        }
    }
    if (!ok) return std::nullopt;
    return compose_transform(translate, degrees, scale);
}

double determinant3(const Matrix3x4& m) {
    const double a = m[0], b = m[1], c = m[2];
    const double d = m[4], e = m[5], f = m[6];
    const double g = m[8], h = m[9], i = m[10];
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

}  // namespace

std::optional<Matrix3x4> read_transform(const Value& v, bool allow_parts) {
    const std::string expected =
        allow_parts
            ? "a transform (12 numbers, 3 rows of 4, or {\"translate\", \"rotate_degrees\", \"scale\"})"
            : "a transform (12 numbers or 3 rows of 4, row-major 3x4)";
    if (v.json().is_object() && allow_parts) return read_transform_parts(v);
    if (!v.json().is_array()) {
        v.fail("expected " + expected + ", found " + describe(v.json()));
        return std::nullopt;
    }
    Matrix3x4 m{};
    if (v.size() == 12) {
        bool ok = true;
        for (std::size_t i = 0; i < 12; ++i) {
            if (auto x = v[i].float32("a transform element", NonFinite::rejected))
                m[i] = *x;
            else
                ok = false;
        }
        if (!ok) return std::nullopt;
        return m;
    }
    if (v.size() == 3 && v.json()[0].is_array()) {
        bool ok = true;
        for (std::size_t row = 0; row < 3; ++row) {
            auto r = v[row].floats<4>("a transform row", NonFinite::rejected);
            if (!r) {
                ok = false;
                continue;
            }
            std::copy(r->begin(), r->end(), m.begin() + static_cast<std::ptrdiff_t>(row * 4));
        }
        if (!ok) return std::nullopt;
        return m;
    }
    v.fail("expected " + expected + ", found " + describe(v.json()));
    return std::nullopt;
}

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

bool read_positions(const Source& s, const Value& v, std::vector<Vec3>& out) {
    if (is_binary_reference(v)) return read_binary_positions(s, v, out);
    if (!v.array("positions (an array of [x, y, z])")) return false;
    bool ok = true;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (auto p = v[i].floats<3>("a position [x, y, z]", NonFinite::spelled))
            out.push_back(*p);
        else
            ok = false;
    }
    return ok;
}

// ---- generators ----

namespace {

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

// The spec of v's "kind", or nullptr after reporting why there is none.
const GeneratorSpec* read_generator_kind(const Value& v, GeneratorUse use, std::string& kind) {
    const std::string what = "a " + std::string(to_string(use)) + " generator";
    if (!v.json().is_object()) {
        v.fail("expected " + what + " (an object with \"kind\"), found " + describe(v.json()));
        return nullptr;
    }
    if (!v.has("kind")) {
        v.fail(what + " needs \"kind\"" + kinds_hint(use, ""));
        return nullptr;
    }
    auto name = v["kind"].string("the generator kind");
    if (!name) return nullptr;
    kind = *name;
    const GeneratorSpec* spec = find_generator(use, kind);
    if (spec != nullptr) return spec;
    std::string other;
    for (const auto& candidate : generator_specs())
        if (candidate.kind == kind && candidate.use != use)
            other = " (" + quote_text(kind) + " is a generator for " + std::string(to_string(candidate.use)) +
                    ", not for " + std::string(to_string(use)) + ")";
    v["kind"].fail("unknown " + std::string(to_string(use)) + " generator " + quote_text(kind) +
                   (other.empty() ? kinds_hint(use, kind) : other));
    return nullptr;
}

// One numeric parameter of generator `kind` into call.params; false after reporting a problem.
bool read_generator_param(const Value& value, const ParamSpec& param, std::string_view kind,
                          GeneratorCall& call) {
    const std::string key(param.name);
    const std::string param_what = "parameter " + quote_text(key);
    auto number = value.number(param_what, NonFinite::rejected);
    if (!number) return false;
    if (param.integer && *number != std::floor(*number)) {
        value.fail(param_what + " must be an integer, found " + format_number(*number));
        return false;
    }
    if (*number < param.min_value || *number > param.max_value) {
        value.fail(param_what + " of generator " + quote_text(kind) + " must be in [" +
                   format_number(param.min_value) + ", " + format_number(param.max_value) + "], found " +
                   format_number(*number));
        return false;
    }
    call.params[key] = *number;
    return true;
}

}  // namespace

std::optional<GeneratorCall> read_generator(const Value& v, GeneratorUse use) {
    GeneratorCall call;
    const GeneratorSpec* spec = read_generator_kind(v, use, call.kind);
    if (spec == nullptr) return std::nullopt;
    const std::string& kind = call.kind;
    std::vector<std::string_view> accepted(generator_common_keys().begin(), generator_common_keys().end());
    const bool takes_target = generator_takes_target(use, kind);
    if (takes_target) accepted.push_back(generator_target_key);
    for (const auto& p : spec->params) accepted.push_back(p.name);
    bool ok = true;
    for (const auto& [key, json_value] : v.json().items()) {
        if (key == "kind") continue;
        const Value value = v[key];
        if (key == "seed") {
            if (auto seed = value.unsigned_integer("seed", 0, std::numeric_limits<uint64_t>::max()))
                call.seed = *seed;
            else
                ok = false;
            continue;
        }
        if (takes_target && key == generator_target_key) {
            if (auto target = read_name(value, "the target geometry"))
                call.target_geometry = *target;
            else
                ok = false;
            continue;
        }
        const ParamSpec* param = nullptr;
        for (const auto& p : spec->params)
            if (p.name == key) param = &p;
        if (param == nullptr) {
            value.fail_at_key("unknown parameter " + quote_text(key) + " of generator " + quote_text(kind) +
                              suggestion(key, accepted));
            ok = false;
            continue;
        }
        if (!read_generator_param(value, *param, kind, call)) ok = false;
    }
    for (const auto& p : spec->params) {
        if (call.params.count(std::string(p.name)) != 0) continue;
        if (p.required && !v.has(p.name)) {
            v.fail("generator " + quote_text(kind) + " needs parameter " + quote_text(p.name) + " (" +
                   std::string(p.description) + ")");
            ok = false;
        }
        call.params[std::string(p.name)] = p.default_value;
    }
    if (!ok) return std::nullopt;
    return call;
}

}  // namespace asb::model::load
