#include "io/json_pointer.hpp"

namespace asb::io::json {

std::string escape_pointer_token(std::string_view token) {
    std::string out;
    out.reserve(token.size());
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string child_pointer(std::string_view parent, std::string_view key) {
    std::string out(parent);
    out += '/';
    out += escape_pointer_token(key);
    return out;
}

std::string child_pointer(std::string_view parent, std::size_t index) {
    std::string out(parent);
    out += '/';
    out += std::to_string(index);
    return out;
}

namespace {

std::string field_error_text(std::string_view file, std::string_view pointer, std::string_view message) {
    std::string text(file);
    text += ": ";
    text += pointer.empty() ? std::string_view("/") : pointer;
    text += ": ";
    text += message;
    return text;
}

}  // namespace

FieldError::FieldError(std::string_view file, std::string_view pointer, std::string_view message)
    : std::runtime_error(field_error_text(file, pointer, message)) {}

}  // namespace asb::io::json
