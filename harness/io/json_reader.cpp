#include "io/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "io/json_double.hpp"
#include "io/text_format.hpp"

namespace asb::io::json {

void CollectingSink::report(const std::string& pointer, Anchor anchor, std::string message) {
    const TextPosition position =
        anchor == Anchor::key ? document_.key_position_of(pointer) : document_.position_of(pointer);
    problems_.push_back(Problem{file_, position, pointer, std::move(message), anchor == Anchor::value_file});
}

void ThrowingSink::report(const std::string& pointer, Anchor, std::string message) {
    throw FieldError(file_, pointer, message);
}

std::string describe(const Json& v) {
    if (const PackedArray* packed = packed_array_of(v)) return "an array of " + std::to_string(packed->rows) + " elements";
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

Value Value::operator[](std::string_view key) const {
    return Value(*sink_, json_->at(key), child_pointer(pointer_, key));
}

Value Value::operator[](std::size_t index) const {
    if (const PackedArray* packed = packed_array_of(*json_)) {
        if (index >= packed->rows) throw std::out_of_range("packed array index " + std::to_string(index));
        auto element = std::make_shared<const Json>(packed->element(index));
        Value out(*sink_, *element, child_pointer(pointer_, index));
        out.element_ = std::move(element);
        return out;
    }
    return Value(*sink_, json_->at(index), child_pointer(pointer_, index));
}

std::size_t Value::size() const {
    if (const PackedArray* packed = packed_array_of(*json_)) return packed->rows;
    return json_->size();
}

void Value::fail_at(std::string_view sub_pointer, std::string message) const {
    sink_->report(pointer_ + std::string(sub_pointer), Anchor::value, std::move(message));
}

bool Value::object(std::string_view what) const {
    if (json_->is_object()) return true;
    fail("expected " + std::string(what) + " (an object), found " + describe(*json_));
    return false;
}

bool Value::object(std::string_view what, std::span<const std::string_view> keys, const KeyHint& hint) const {
    if (!object(what)) return false;
    for (const auto& [key, value] : json_->items()) {
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
        const std::string given = hint ? hint(key) : std::string();
        (*this)[key].fail_at_key("unknown key " + quote_text(key) + " in " + std::string(what) +
                                 (given.empty() ? suggestion(key, keys) : given));
    }
    return true;
}

bool Value::array(std::string_view expected) const {
    if (json_->is_array() || packed_array_of(*json_)) return true;
    fail("expected " + std::string(expected) + ", found " + describe(*json_));
    return false;
}

std::optional<std::string> Value::string(std::string_view what) const {
    if (!json_->is_string()) {
        fail("expected " + std::string(what) + " (a string), found " + describe(*json_));
        return std::nullopt;
    }
    return json_->get<std::string>();
}

std::optional<bool> Value::boolean(std::string_view what) const {
    if (!json_->is_boolean()) {
        fail("expected " + std::string(what) + " (true or false), found " + describe(*json_));
        return std::nullopt;
    }
    return json_->get<bool>();
}

std::optional<uint64_t> Value::unsigned_integer(std::string_view what, uint64_t min_value, uint64_t max_value,
                                                std::string_view limit) const {
    const Json& v = *json_;
    uint64_t value = 0;
    if (v.is_number_unsigned()) {
        value = v.get<uint64_t>();
    } else if (v.is_number_integer()) {
        fail(std::string(what) + " must be a non-negative integer, found " + describe(v));
        return std::nullopt;
    } else if (v.is_number_float()) {
        const double d = v.get<double>();
        if (d < 0 || d != std::floor(d) || d > 1.8e19) {
            fail(std::string(what) + " must be a non-negative integer, found " + describe(v));
            return std::nullopt;
        }
        value = static_cast<uint64_t>(d);
    } else {
        fail("expected " + std::string(what) + " (a non-negative integer), found " + describe(v));
        return std::nullopt;
    }
    if (value < min_value) {
        fail(std::string(what) + " must be at least " + std::to_string(min_value) + ", found " +
             std::to_string(value));
        return std::nullopt;
    }
    if (value > max_value) {
        fail(std::string(what) + " must be at most " + std::to_string(max_value) +
             (limit.empty() ? "" : " (" + std::string(limit) + ")") + ", found " + std::to_string(value));
        return std::nullopt;
    }
    return value;
}

std::optional<uint32_t> Value::u32(std::string_view what, uint32_t min_value, uint32_t max_value,
                                   std::string_view limit) const {
    auto value = unsigned_integer(what, min_value, max_value, limit.empty() ? "32 bits" : limit);
    if (!value) return std::nullopt;
    return static_cast<uint32_t>(*value);
}

std::optional<double> Value::number(std::string_view what, NonFinite non_finite) const {
    const Json& v = *json_;
    if (v.is_number()) return v.get<double>();
    const bool spelled = non_finite == NonFinite::spelled;
    if (spelled && v.is_string()) {
        if (auto special = double_from_json_string(v.get_ref<const std::string&>())) return *special;
        fail("expected " + std::string(what) + " (a number, or \"nan\", \"inf\", \"-inf\"), found " +
             describe(v));
        return std::nullopt;
    }
    fail("expected " + std::string(what) +
         (spelled ? " (a number, or \"nan\", \"inf\", \"-inf\")" : " (a number)") + ", found " + describe(v));
    return std::nullopt;
}

std::optional<float> Value::float32(std::string_view what, NonFinite non_finite) const {
    auto value = number(what, non_finite);
    if (!value) return std::nullopt;
    // Values up to half an ulp above FLT_MAX round to FLT_MAX; beyond that they would be infinite.
    constexpr double float_max = std::numeric_limits<float>::max();
    constexpr double rounding_limit = 340282356779733661637539395458142568448.0;  // 2^128 - 2^103
    if (std::isfinite(*value) && std::fabs(*value) >= rounding_limit) {
        fail(std::string(what) + " " + format_number(*value) +
             " is beyond the range of a 32-bit float (write \"inf\" if infinity is meant)");
        return std::nullopt;
    }
    if (std::isfinite(*value) && std::fabs(*value) > float_max)
        return static_cast<float>(std::copysign(float_max, *value));
    return static_cast<float>(*value);
}

std::optional<uint32_t> Value::enumerator(std::string_view what, std::span<const NamedValue> table) const {
    auto text = string(what);
    if (!text) return std::nullopt;
    if (const auto* entry = find_name(table, *text)) return entry->value;
    fail("unknown " + std::string(what) + " " + quote_text(*text) + suggestion(*text, names_of(table)));
    return std::nullopt;
}

std::optional<std::vector<uint32_t>> Value::enumerators(std::string_view what,
                                                        std::span<const NamedValue> table) const {
    if (!json_->is_array()) {
        fail("expected a list of " + std::string(what) + " names (an array of strings), found " +
             describe(*json_));
        return std::nullopt;
    }
    std::vector<uint32_t> out;
    std::set<std::string> seen;
    bool ok = true;
    for (std::size_t i = 0; i < size(); ++i) {
        const Value element = (*this)[i];
        auto value = element.enumerator(what, table);
        if (!value) {
            ok = false;
            continue;
        }
        const auto& name = element.json().get_ref<const std::string&>();
        if (!seen.insert(name).second) {
            element.fail(std::string(what) + " " + quote_text(name) + " is listed twice");
            ok = false;
            continue;
        }
        out.push_back(*value);
    }
    if (!ok) return std::nullopt;
    return out;
}

std::optional<uint32_t> Value::flag_bits(std::string_view what, std::span<const NamedValue> table) const {
    auto list = enumerators(what, table);
    if (!list) return std::nullopt;
    uint32_t bits = 0;
    for (auto bit : *list) bits |= bit;
    return bits;
}

}  // namespace asb::io::json
