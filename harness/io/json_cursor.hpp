// A value of a parsed JSON document with its JSON pointer: the cursor that io/json_fields.hpp
// reads described structs through, throwing io::json::FieldError ("file: /pointer: message") at
// the first problem. results.json reads with it; unknown members are not its concern (a
// description reads only the members it names).
//
// Internal to the stages that read JSON files: it includes nlohmann/json.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace asb::io::json {

class PointerCursor {
  public:
    using Json = nlohmann::ordered_json;

    // `file_label` names the file in messages; it and `value` must outlive the cursor.
    PointerCursor(const std::string& file_label, const Json& value, std::string pointer = {})
        : file_label_(&file_label), value_(&value), pointer_(std::move(pointer)) {}

    const std::string& pointer() const { return pointer_; }
    [[noreturn]] void fail(const std::string& message) const;

    void require_object() const;
    bool has(std::string_view key) const;
    PointerCursor member(std::string_view key) const;  // "missing required key" when absent
    bool is_null() const { return value_->is_null(); }

    std::string string() const;
    bool boolean() const;
    int integer() const;
    uint64_t u64() const;
    uint32_t u32() const;
    double real() const;  // a number, or "nan", "inf", "-inf" (io/json_double.hpp)

    template <typename Visit>
    void for_each_element(Visit visit) const {
        require_array();
        for (std::size_t i = 0; i < value_->size(); ++i) visit(element(i));
    }
    // Each member, in file order.
    template <typename Visit>
    void for_each_member(Visit visit) const {
        require_object();
        for (auto it = value_->begin(); it != value_->end(); ++it) visit(it.key(), child(it.key(), it.value()));
    }

  private:
    void require_array() const;
    PointerCursor element(std::size_t index) const;
    PointerCursor child(std::string_view key, const Json& value) const;

    const std::string* file_label_;
    const Json* value_;
    std::string pointer_;
};

}  // namespace asb::io::json
