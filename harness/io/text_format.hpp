// Spellings shared by every stage that writes values into messages, names or files, so that one
// value reads the same wherever it appears: numbers, hex, quoted text and "did you mean" hints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace asb::io {

// `value` with at most `significant_digits` significant digits, like printf's %g; NaN and the
// infinities are "nan", "inf" and "-inf" (the spellings of io/json_double.hpp, never "-nan").
std::string format_number(double value, int significant_digits = 9);

// A byte count for people: "512 B", "1.5 KiB", "20 MiB", "61.2 GiB" (three significant digits).
std::string format_bytes(uint64_t bytes);

// `value` in lower-case hexadecimal, zero-padded to at least `min_digits` digits.
std::string hex_digits(uint64_t value, int min_digits = 1);

// Each byte as two lower-case hex digits, in order (UUIDs in names and reports).
std::string hex_bytes(std::span<const uint8_t> bytes);

// `text` in double quotes for a message: at most 60 characters (then "..."), '"' and '\\'
// escaped, control characters as '?'.
std::string quote_text(std::string_view text);

// "; did you mean "x"?" when a candidate is close to `found`, else "; expected one of: a, b, c".
std::string suggestion(std::string_view found, std::span<const std::string_view> candidates);

}  // namespace asb::io
