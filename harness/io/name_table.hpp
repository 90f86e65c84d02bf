// Tables of names for enumerations and flag bits, as files spell them. JSON readers look names
// up in them; writers spell values with them.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace asb::io {

struct NamedValue {
    std::string_view name;
    uint32_t value;
};

// The name of `value` in `table`, or "" when it has none.
inline std::string_view name_of(std::span<const NamedValue> table, uint32_t value) {
    for (const auto& entry : table)
        if (entry.value == value) return entry.name;
    return {};
}

// The entry named `name`, or nullptr.
inline const NamedValue* find_name(std::span<const NamedValue> table, std::string_view name) {
    for (const auto& entry : table)
        if (entry.name == name) return &entry;
    return nullptr;
}

inline std::vector<std::string_view> names_of(std::span<const NamedValue> table) {
    std::vector<std::string_view> names;
    for (const auto& entry : table) names.push_back(entry.name);
    return names;
}

}  // namespace asb::io
