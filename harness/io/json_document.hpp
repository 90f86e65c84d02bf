// A small strict JSON reader that parses into nlohmann::json and remembers where every value
// and every object key starts (line:column, 1-based, columns counted in code points), keyed
// by JSON pointer, so that io/json_reader.hpp can place each problem in the text. Internal to
// the stages that read JSON: their public headers keep nlohmann/json out.
#pragma once

#include <cstddef>
#include <memory>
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

// A large array of numbers, or of rows of equally many numbers, that read_document packed
// (ReadOptions::pack_numeric_arrays_from): the numbers and their positions in flat vectors, where
// the DOM would hold a JSON value per number and an allocation per row (over 3x the text of a
// positions array). The document's value at its pointer is a placeholder: packed_array_of()
// finds the array from it, and io/json_reader.hpp's Value reads it like any array.
struct PackedArray {
    std::size_t rows = 0;
    std::size_t width = 0;       // 0: each row is a number; k > 0: each row is an array of k numbers
    std::vector<double> values;  // NaN and the infinities stand for the strings "nan", "inf", "-inf"
    std::vector<bool> integers;  // whether each number was written as an integer (no '.', no exponent)
    std::vector<TextPosition> row_positions;    // width > 0: where each row's '[' is
    std::vector<TextPosition> value_positions;  // of each number

    // Row `row` as read_document without packing gives it.
    nlohmann::json element(std::size_t row) const;
};

// The packed array a placeholder value stands for, or nullptr for any other value.
const PackedArray* packed_array_of(const nlohmann::json& value);

struct Document {
    nlohmann::json root;
    // The arrays the root's placeholders stand for, by the pointer of each.
    std::unordered_map<std::string, std::shared_ptr<const PackedArray>> packed_arrays;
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

struct ReadOptions {
    // Arrays of at least this many numbers (flat, or rows of equally many) become PackedArrays;
    // 0: none does. Only for readers that read arrays through io::json::Value.
    std::size_t pack_numeric_arrays_from = 0;
};

// Strict RFC 8259 JSON: no comments, no trailing commas, UTF-8 only, duplicate keys are errors.
ReadResult read_document(std::string_view text, const ReadOptions& options = {});

}  // namespace asb::io::json
