#include "io/json_cursor.hpp"

#include <limits>

#include "io/json_double.hpp"
#include "io/json_pointer.hpp"

namespace asb::io::json {

namespace {

std::string type_name(const PointerCursor::Json& value) {
    if (value.is_number_unsigned()) return "unsigned integer";
    if (value.is_number_integer()) return "integer";
    if (value.is_number_float()) return "number";
    return value.type_name();
}

}  // namespace

void PointerCursor::fail(const std::string& message) const {
    throw FieldError(*file_label_, pointer_, message);
}

void PointerCursor::require_object() const {
    if (!value_->is_object()) fail("expected an object, got " + type_name(*value_));
}

void PointerCursor::require_array() const {
    if (!value_->is_array()) fail("expected an array, got " + type_name(*value_));
}

bool PointerCursor::has(std::string_view key) const {
    require_object();
    return value_->contains(key);
}

PointerCursor PointerCursor::member(std::string_view key) const {
    require_object();
    const auto found = value_->find(key);
    if (found == value_->end()) fail("missing required key \"" + std::string(key) + "\"");
    return child(key, *found);
}

PointerCursor PointerCursor::child(std::string_view key, const Json& value) const {
    return PointerCursor(*file_label_, value, child_pointer(pointer_, key));
}

PointerCursor PointerCursor::element(std::size_t index) const {
    return PointerCursor(*file_label_, (*value_)[index], child_pointer(pointer_, index));
}

std::string PointerCursor::string() const {
    if (!value_->is_string()) fail("expected a string, got " + type_name(*value_));
    return value_->get<std::string>();
}

bool PointerCursor::boolean() const {
    if (!value_->is_boolean()) fail("expected true or false, got " + type_name(*value_));
    return value_->get<bool>();
}

int PointerCursor::integer() const {
    if (!value_->is_number_integer()) fail("expected an integer, got " + type_name(*value_));
    const int64_t wide = value_->get<int64_t>();
    if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max())
        fail("value does not fit 32 bits");
    return static_cast<int>(wide);
}

uint64_t PointerCursor::u64() const {
    if (value_->is_number_unsigned()) return value_->get<uint64_t>();
    if (value_->is_number_integer()) fail("expected an unsigned integer, got a negative integer");
    fail("expected an unsigned integer, got " + type_name(*value_));
}

uint32_t PointerCursor::u32() const {
    const uint64_t wide = u64();
    if (wide > std::numeric_limits<uint32_t>::max()) fail("value does not fit 32 bits");
    return static_cast<uint32_t>(wide);
}

double PointerCursor::real() const {
    if (value_->is_number()) return value_->get<double>();
    if (value_->is_string()) {
        const auto& text = value_->get_ref<const std::string&>();
        if (auto special = double_from_json_string(text)) return *special;
        fail("expected a number or \"nan\", \"inf\", \"-inf\", got the string \"" + text + "\"");
    }
    fail("expected a number, got " + type_name(*value_));
}

}  // namespace asb::io::json
