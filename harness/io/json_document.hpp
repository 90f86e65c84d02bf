// A small strict JSON reader that parses into nlohmann::json and remembers where every value
// and every object key starts (line:column, 1-based, columns counted in code points), keyed
// by JSON pointer, so that io/json_reader.hpp can place each problem in the text. Internal to
// the stages that read JSON: their public headers keep nlohmann/json out.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/json_pointer.hpp"

namespace asb::io::json {

struct TextPosition {
    int line = 1;
    int column = 1;

    bool operator==(const TextPosition&) const = default;
};

struct ReadError {
    TextPosition position;
    std::string pointer;  // of the duplicate member, or for syntax errors of the last value started
    std::string message;
};

struct Document {
    nlohmann::json root;
    std::unordered_map<std::string, TextPosition> value_positions;  // pointer -> first character of the value
    std::unordered_map<std::string, TextPosition>
        key_positions;  // pointer -> opening quote of the member's key

    // Position of the value at `pointer`, or of its nearest ancestor that has one.
    TextPosition position_of(std::string_view pointer) const;
    // Position of the key of the member at `pointer` (its value's when not a member).
    TextPosition key_position_of(std::string_view pointer) const;
};

struct ReadResult {
    std::optional<Document> document;  // set when the text is syntactically valid JSON
    // A syntax error (at most one: reading stops there) and every duplicate key.
    std::vector<ReadError> errors;
};

inline constexpr int max_nesting_depth = 256;

// Strict RFC 8259 JSON: no comments, no trailing commas, UTF-8 only, duplicate keys are errors.
ReadResult read_document(std::string_view text);

}  // namespace asb::io::json
