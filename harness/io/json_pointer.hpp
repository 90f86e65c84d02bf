// JSON pointers (RFC 6901) as every JSON reader of asbench names the value at fault, and the
// exception a reader that stops at the first problem throws. No JSON library needed.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace asb::io::json {

// "~" -> "~0", "/" -> "~1".
std::string escape_pointer_token(std::string_view token);
std::string child_pointer(std::string_view parent, std::string_view key);
std::string child_pointer(std::string_view parent, std::size_t index);

// "file: /pointer: message"; the whole document's pointer "" is written "/".
class FieldError : public std::runtime_error {
  public:
    FieldError(std::string_view file, std::string_view pointer, std::string_view message);
};

}  // namespace asb::io::json
