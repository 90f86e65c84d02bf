#include "io/json_document.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <system_error>

#include "io/json_double.hpp"
#include "io/text_format.hpp"

namespace asb::io::json {

namespace {

std::string_view parent_of(std::string_view pointer) {
    const auto slash = pointer.rfind('/');
    if (slash == std::string_view::npos) return {};
    return pointer.substr(0, slash);
}

// A placeholder's binary subtype: JSON text cannot make a binary value, so only read_document's
// placeholders have one.
constexpr std::uint64_t packed_subtype = 0x5041;

nlohmann::json placeholder_of(const PackedArray* array) {
    std::vector<std::uint8_t> bytes(sizeof array);
    std::memcpy(bytes.data(), &array, sizeof array);
    return nlohmann::json::binary(std::move(bytes), packed_subtype);
}

// "/5" or "/5/1" below a packed array: the position of that row or number.
std::optional<TextPosition> packed_position(const PackedArray& array, std::string_view rest) {
    std::size_t index[2] = {0, 0};
    int count = 0;
    while (!rest.empty() && count < 2) {
        if (rest.front() != '/') return std::nullopt;
        rest.remove_prefix(1);
        const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), index[count]);
        if (ec != std::errc() || end == rest.data()) return std::nullopt;
        rest.remove_prefix(static_cast<std::size_t>(end - rest.data()));
        ++count;
    }
    if (!rest.empty() || count == 0 || index[0] >= array.rows) return std::nullopt;
    if (array.width == 0) return count == 1 ? std::optional(array.value_positions[index[0]]) : std::nullopt;
    if (count == 1) return array.row_positions[index[0]];
    if (index[1] >= array.width) return std::nullopt;
    return array.value_positions[index[0] * array.width + index[1]];
}

// As the DOM holds it: integers written as integers, the rest as doubles.
nlohmann::json scalar_of(double x, bool integer) {
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    if (integer) {
        if (x >= 0) return static_cast<std::uint64_t>(x);
        return static_cast<std::int64_t>(x);
    }
    return x;
}

}  // namespace

nlohmann::json PackedArray::element(std::size_t row) const {
    if (width == 0) return scalar_of(values.at(row), integers.at(row));
    nlohmann::json out = nlohmann::json::array();
    out.get_ref<nlohmann::json::array_t&>().reserve(width);
    for (std::size_t i = 0; i < width; ++i) out.push_back(scalar_of(values.at(row * width + i), integers.at(row * width + i)));
    return out;
}

const PackedArray* packed_array_of(const nlohmann::json& value) {
    if (!value.is_binary()) return nullptr;
    const auto& bytes = value.get_binary();
    if (!bytes.has_subtype() || bytes.subtype() != packed_subtype || bytes.size() != sizeof(PackedArray*))
        return nullptr;
    const PackedArray* array = nullptr;
    std::memcpy(&array, bytes.data(), sizeof array);
    return array;
}

TextPosition Document::position_of(std::string_view pointer) const {
    std::string_view current = pointer;
    while (true) {
        if (!packed_arrays.empty() && current.size() < pointer.size())
            if (auto it = packed_arrays.find(std::string(current)); it != packed_arrays.end())
                if (auto p = packed_position(*it->second, pointer.substr(current.size()))) return *p;
        if (auto it = value_positions.find(std::string(current)); it != value_positions.end())
            return it->second;
        if (current.empty()) return {};
        current = parent_of(current);
    }
}

TextPosition Document::key_position_of(std::string_view pointer) const {
    if (auto it = key_positions.find(std::string(pointer)); it != key_positions.end()) return it->second;
    return position_of(pointer);
}

namespace {

struct SyntaxError {
    TextPosition position;
    std::string pointer;
    std::string message;
};

std::string describe_character(std::string_view text, std::size_t offset) {
    if (offset >= text.size()) return "end of file";
    const auto c = static_cast<unsigned char>(text[offset]);
    if (c == '\n') return "a line break";
    if (c == '\t') return "a tab";
    if (c < 0x20 || c == 0x7f) return "control character 0x" + hex_digits(c, 2);
    if (c >= 0x80) return "a non-ASCII character";
    return std::string("'") + static_cast<char>(c) + "'";
}

class Reader {
  public:
    Reader(std::string_view text, const ReadOptions& options, Document& document, std::vector<ReadError>& errors)
        : text_(text), options_(options), document_(document), errors_(errors) {}

    void read_root() {
        skip_whitespace();
        if (at_end()) fail_here("expected a JSON value, found end of file (the file is empty)");
        read_value(document_.root, "", 0, true);
        skip_whitespace();
        if (!at_end())
            fail_here("expected end of file after the JSON value, found " +
                      describe_character(text_, offset_));
    }

  private:
    [[noreturn]] void fail_at(TextPosition position, std::string message) {
        throw SyntaxError{position, context_pointer_, std::move(message)};
    }
    [[noreturn]] void fail_here(std::string message) { fail_at(position_, std::move(message)); }

    bool at_end() const { return offset_ >= text_.size(); }
    char peek() const { return text_[offset_]; }

    void advance() {
        const auto c = static_cast<unsigned char>(text_[offset_]);
        ++offset_;
        if (c == '\n') {
            ++position_.line;
            position_.column = 1;
        } else if ((c & 0xC0) != 0x80) {
            ++position_.column;  // columns count code points: continuation bytes do not start one
        }
    }

    void skip_whitespace() {
        while (!at_end()) {
            const char c = peek();
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
                advance();
            } else if (c == '/' && offset_ + 1 < text_.size() &&
                       (text_[offset_ + 1] == '/' || text_[offset_ + 1] == '*')) {
                fail_here("comments are not allowed in JSON");
            } else {
                break;
            }
        }
    }

    void record_value(const std::string& pointer, TextPosition position, bool recording) {
        if (recording) document_.value_positions.emplace(pointer, position);
    }

    void read_value(nlohmann::json& out, const std::string& pointer, int depth, bool recording) {
        if (depth > max_nesting_depth)
            fail_here("nesting deeper than " + std::to_string(max_nesting_depth) + " levels");
        if (at_end()) fail_here("expected a JSON value, found end of file");
        const TextPosition start = position_;
        record_value(pointer, start, recording);
        context_pointer_ = pointer;
        const char c = peek();
        switch (c) {
            case '{':
                read_object(out, pointer, depth, recording);
                return;
            case '[':
                if (options_.pack_numeric_arrays_from > 0 && try_read_packed(out, pointer, recording)) return;
                read_array(out, pointer, depth, recording);
                return;
            case '"':
                out = read_string();
                return;
            case 't':
                read_literal("true");
                out = true;
                return;
            case 'f':
                read_literal("false");
                out = false;
                return;
            case 'n':
                read_literal("null");
                out = nullptr;
                return;
            default:
                break;
        }
        if (c == '-' || (c >= '0' && c <= '9')) {
            read_number(out);
            return;
        }
        if (c == ']' || c == '}')
            fail_here("expected a JSON value, found '" + std::string(1, c) + "' (trailing comma?)");
        if (c == '\'') fail_here("expected a JSON value, found ''' (JSON strings use double quotes)");
        fail_here("expected a JSON value, found " + describe_character(text_, offset_));
    }

    void read_literal(std::string_view word) {
        const TextPosition start = position_;
        std::size_t length = 0;
        while (offset_ + length < text_.size() &&
               std::isalnum(static_cast<unsigned char>(text_[offset_ + length])))
            ++length;
        if (text_.substr(offset_, length) != word)
            fail_at(start, "expected a JSON value, found '" +
                               std::string(text_.substr(offset_, std::min<std::size_t>(length, 20))) +
                               "' (literals are true, false and null; strings need double quotes)");
        for (std::size_t i = 0; i < length; ++i) advance();
    }

    void read_object(nlohmann::json& out, const std::string& pointer, int depth, bool recording) {
        const TextPosition open = position_;
        advance();  // {
        out = nlohmann::json::object();
        skip_whitespace();
        if (!at_end() && peek() == '}') {
            advance();
            return;
        }
        while (true) {
            skip_whitespace();
            if (at_end()) fail_at(open, "unterminated object: '{' is never closed");
            if (peek() != '"') {
                if (peek() == '}') fail_here("expected a member name after ',', found '}' (trailing comma)");
                fail_here("expected a member name in double quotes, found " +
                          describe_character(text_, offset_));
            }
            const TextPosition key_start = position_;
            std::string key = read_string();
            skip_whitespace();
            if (at_end() || peek() != ':')
                fail_here("expected ':' after member name \"" + key + "\", found " +
                          describe_character(text_, offset_));
            advance();
            skip_whitespace();
            const std::string member_pointer = child_pointer(pointer, key);
            if (out.contains(key)) {
                if (recording) {
                    const TextPosition first = document_.key_positions.at(member_pointer);
                    errors_.push_back(ReadError{key_start, member_pointer,
                                                "duplicate key \"" + key + "\" (first defined at line " +
                                                    std::to_string(first.line) + ", column " +
                                                    std::to_string(first.column) + ")"});
                }
                nlohmann::json ignored;
                read_value(ignored, member_pointer, depth + 1, false);
            } else {
                if (recording) document_.key_positions.emplace(member_pointer, key_start);
                nlohmann::json& slot = out[key];
                read_value(slot, member_pointer, depth + 1, recording);
            }
            skip_whitespace();
            if (at_end()) fail_at(open, "unterminated object: '{' is never closed");
            if (peek() == ',') {
                advance();
                continue;
            }
            if (peek() == '}') {
                advance();
                return;
            }
            fail_here("expected ',' or '}' after the value of \"" + key + "\", found " +
                      describe_character(text_, offset_));
        }
    }

    void read_array(nlohmann::json& out, const std::string& pointer, int depth, bool recording) {
        const TextPosition open = position_;
        advance();  // [
        out = nlohmann::json::array();
        skip_whitespace();
        if (!at_end() && peek() == ']') {
            advance();
            return;
        }
        while (true) {
            skip_whitespace();
            if (at_end()) fail_at(open, "unterminated array: '[' is never closed");
            if (peek() == ']') fail_here("expected a value after ',', found ']' (trailing comma)");
            nlohmann::json element;
            read_value(element, child_pointer(pointer, out.size()), depth + 1, recording);
            out.push_back(std::move(element));
            skip_whitespace();
            if (at_end()) fail_at(open, "unterminated array: '[' is never closed");
            if (peek() == ',') {
                advance();
                continue;
            }
            if (peek() == ']') {
                advance();
                return;
            }
            fail_here("expected ',' or ']' after array element " + std::to_string(out.size() - 1) +
                      ", found " + describe_character(text_, offset_));
        }
    }

    // A packed array when the array at offset_ is one of at least pack_numeric_arrays_from
    // numbers; otherwise (anything else in it, a syntax error, fewer numbers) false with nothing
    // read, and read_array reads it (and reports its errors) as before.
    bool try_read_packed(nlohmann::json& out, const std::string& pointer, bool recording) {
        const std::size_t saved_offset = offset_;
        const TextPosition saved_position = position_;
        auto packed = std::make_shared<PackedArray>();
        bool ok = false;
        try {
            ok = read_packed(*packed);
        } catch (const SyntaxError&) {
            ok = false;
        }
        if (!ok || packed->values.size() < options_.pack_numeric_arrays_from) {
            offset_ = saved_offset;
            position_ = saved_position;
            context_pointer_ = pointer;
            return false;
        }
        out = placeholder_of(packed.get());
        // A duplicate member's value (not recording) is read and dropped with its placeholder.
        if (recording) document_.packed_arrays.emplace(pointer, std::move(packed));
        return true;
    }

    bool read_packed(PackedArray& p) {
        advance();  // [
        skip_whitespace();
        if (at_end() || peek() == ']') return false;
        const bool rows = peek() == '[';
        while (true) {
            skip_whitespace();
            if (at_end()) return false;
            if (rows) {
                if (peek() != '[') return false;
                p.row_positions.push_back(position_);
                advance();
                std::size_t k = 0;
                while (true) {
                    skip_whitespace();
                    if (!read_packed_number(p)) return false;
                    ++k;
                    const Separator next = separator();
                    if (next == Separator::bad) return false;
                    if (next == Separator::closed) break;
                }
                if (p.width == 0) p.width = k;
                if (k != p.width) return false;
            } else if (!read_packed_number(p)) {
                return false;
            }
            ++p.rows;
            const Separator next = separator();
            if (next == Separator::bad) return false;
            if (next == Separator::closed) return true;
        }
    }

    // After an element of an array: "," (another follows) or "]" (the array is closed), either
    // consumed; anything else, or the end of the text, is bad.
    enum class Separator { more, closed, bad };
    Separator separator() {
        skip_whitespace();
        if (at_end()) return Separator::bad;
        const char c = peek();
        if (c != ',' && c != ']') return Separator::bad;
        advance();
        return c == ',' ? Separator::more : Separator::closed;
    }

    // A number, or one of the strings "nan", "inf", "-inf"; false for anything else.
    bool read_packed_number(PackedArray& p) {
        if (at_end()) return false;
        const char c = peek();
        const TextPosition start = position_;
        double x = 0;
        bool integer = false;
        if (c == '"') {
            const auto special = double_from_json_string(read_string());
            if (!special) return false;
            x = *special;
        } else if (c == '-' || (c >= '0' && c <= '9')) {
            nlohmann::json number;
            read_number(number);
            constexpr std::uint64_t exact = std::uint64_t{1} << 53;  // integers a double holds exactly
            if (number.is_number_unsigned()) {
                if (number.get<std::uint64_t>() > exact) return false;
            } else if (number.is_number_integer()) {
                if (number.get<std::int64_t>() < -static_cast<std::int64_t>(exact)) return false;
            }
            x = number.get<double>();
            integer = !number.is_number_float();
        } else {
            return false;
        }
        p.values.push_back(x);
        p.integers.push_back(integer);
        p.value_positions.push_back(start);
        return true;
    }

    static void append_utf8(std::string& out, uint32_t code_point) {
        if (code_point < 0x80) {
            out += static_cast<char>(code_point);
        } else if (code_point < 0x800) {
            out += static_cast<char>(0xC0 | (code_point >> 6));
            out += static_cast<char>(0x80 | (code_point & 0x3F));
        } else if (code_point < 0x10000) {
            out += static_cast<char>(0xE0 | (code_point >> 12));
            out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code_point & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | (code_point >> 18));
            out += static_cast<char>(0x80 | ((code_point >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code_point & 0x3F));
        }
    }

    uint32_t read_hex4() {
        uint32_t value = 0;
        for (int i = 0; i < 4; ++i) {
            if (at_end()) fail_here("unterminated \\u escape: expected 4 hex digits, found end of file");
            const char c = peek();
            uint32_t digit = 0;
            if (c >= '0' && c <= '9')
                digit = static_cast<uint32_t>(c - '0');
            else if (c >= 'a' && c <= 'f')
                digit = static_cast<uint32_t>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F')
                digit = static_cast<uint32_t>(c - 'A' + 10);
            else
                fail_here("invalid \\u escape: expected a hex digit, found " +
                          describe_character(text_, offset_));
            value = value * 16 + digit;
            advance();
        }
        return value;
    }

    // Validates one UTF-8 sequence starting at offset_ and copies it.
    void copy_utf8_sequence(std::string& out) {
        const auto lead = static_cast<unsigned char>(peek());
        int length = 0;
        uint32_t code_point = 0;
        if (lead >= 0xC2 && lead <= 0xDF) {
            length = 2;
            code_point = lead & 0x1F;
        } else if (lead >= 0xE0 && lead <= 0xEF) {
            length = 3;
            code_point = lead & 0x0F;
        } else if (lead >= 0xF0 && lead <= 0xF4) {
            length = 4;
            code_point = lead & 0x07;
        } else {
            fail_here("invalid UTF-8 byte in string");
        }
        if (offset_ + static_cast<std::size_t>(length) > text_.size())
            fail_here("truncated UTF-8 sequence in string");
        for (int i = 1; i < length; ++i) {
            const auto c = static_cast<unsigned char>(text_[offset_ + static_cast<std::size_t>(i)]);
            if ((c & 0xC0) != 0x80) fail_here("invalid UTF-8 sequence in string");
            code_point = (code_point << 6) | (c & 0x3F);
        }
        const bool overlong = (length == 3 && code_point < 0x800) || (length == 4 && code_point < 0x10000);
        if (overlong || code_point > 0x10FFFF || (code_point >= 0xD800 && code_point <= 0xDFFF))
            fail_here("invalid UTF-8 sequence in string");
        out.append(text_.substr(offset_, static_cast<std::size_t>(length)));
        for (int i = 0; i < length; ++i) advance();
    }

    std::string read_string() {
        const TextPosition open = position_;
        advance();  // "
        std::string out;
        while (true) {
            if (at_end()) fail_at(open, "unterminated string: the closing '\"' is missing");
            const auto c = static_cast<unsigned char>(peek());
            if (c == '"') {
                advance();
                return out;
            }
            if (c == '\n') fail_at(open, "unterminated string: a line break before the closing '\"'");
            if (c < 0x20) fail_here("control character in string (write it as a \\u escape)");
            if (c >= 0x80) {
                copy_utf8_sequence(out);
                continue;
            }
            if (c != '\\') {
                out += static_cast<char>(c);
                advance();
                continue;
            }
            const TextPosition escape_start = position_;
            advance();
            if (at_end()) fail_at(open, "unterminated string: the closing '\"' is missing");
            const char e = peek();
            switch (e) {
                case '"':
                    out += '"';
                    break;
                case '\\':
                    out += '\\';
                    break;
                case '/':
                    out += '/';
                    break;
                case 'b':
                    out += '\b';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'n':
                    out += '\n';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'u': {
                    advance();
                    uint32_t code_point = read_hex4();
                    if (code_point >= 0xDC00 && code_point <= 0xDFFF)
                        fail_at(escape_start,
                                "invalid \\u escape: a low surrogate without a high surrogate before it");
                    if (code_point >= 0xD800 && code_point <= 0xDBFF) {
                        if (offset_ + 1 >= text_.size() || text_[offset_] != '\\' ||
                            text_[offset_ + 1] != 'u')
                            fail_at(escape_start,
                                    "invalid \\u escape: a high surrogate must be followed by a \\u low "
                                    "surrogate");
                        advance();
                        advance();
                        const uint32_t low = read_hex4();
                        if (low < 0xDC00 || low > 0xDFFF)
                            fail_at(escape_start,
                                    "invalid \\u escape: a high surrogate must be followed by a \\u low "
                                    "surrogate");
                        code_point = 0x10000 + ((code_point - 0xD800) << 10) + (low - 0xDC00);
                    }
                    append_utf8(out, code_point);
                    continue;
                }
                default:
                    fail_at(escape_start,
                            "invalid escape '\\" + describe_character(text_, offset_).substr(1) +
                                " in string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)");
            }
            advance();
        }
    }

    void read_number(nlohmann::json& out) {
        const TextPosition start = position_;
        const std::size_t begin = offset_;
        auto digit_here = [&] { return !at_end() && peek() >= '0' && peek() <= '9'; };
        bool is_integer = true;
        if (peek() == '-') advance();
        if (!digit_here())
            fail_here("invalid number: expected a digit after '-', found " +
                      describe_character(text_, offset_));
        if (peek() == '0') {
            advance();
            if (digit_here()) fail_at(start, "invalid number: leading zeros are not allowed");
        } else {
            while (digit_here()) advance();
        }
        if (!at_end() && peek() == '.') {
            is_integer = false;
            advance();
            if (!digit_here())
                fail_here("invalid number: expected a digit after '.', found " +
                          describe_character(text_, offset_));
            while (digit_here()) advance();
        }
        if (!at_end() && (peek() == 'e' || peek() == 'E')) {
            is_integer = false;
            advance();
            if (!at_end() && (peek() == '+' || peek() == '-')) advance();
            if (!digit_here())
                fail_here("invalid number: expected a digit in the exponent, found " +
                          describe_character(text_, offset_));
            while (digit_here()) advance();
        }
        if (!at_end() && (std::isalpha(static_cast<unsigned char>(peek())) || peek() == '_'))
            fail_here("invalid number: unexpected " + describe_character(text_, offset_) +
                      " after the digits");
        const std::string_view digits = text_.substr(begin, offset_ - begin);
        if (is_integer) {
            if (digits[0] == '-') {
                int64_t value = 0;
                const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
                if (ec == std::errc() && end == digits.data() + digits.size()) {
                    out = value;
                    return;
                }
            } else {
                uint64_t value = 0;
                const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
                if (ec == std::errc() && end == digits.data() + digits.size()) {
                    out = value;
                    return;
                }
            }
        }
        double value = 0;
        const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
        if (ec == std::errc::result_out_of_range) {
            // Underflow to zero is harmless; overflow is not representable.
            bool exponent_negative = false;
            const auto e = digits.find_first_of("eE");
            if (e != std::string_view::npos && e + 1 < digits.size() && digits[e + 1] == '-')
                exponent_negative = true;
            if (!exponent_negative)
                fail_at(start, "number " + std::string(digits) + " is out of range of a double");
            out = digits[0] == '-' ? -0.0 : 0.0;
            return;
        }
        if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value))
            fail_at(start, "number " + std::string(digits) + " is out of range of a double");
        out = value;
    }

    std::string_view text_;
    const ReadOptions& options_;
    Document& document_;
    std::vector<ReadError>& errors_;
    std::size_t offset_ = 0;
    TextPosition position_{};
    std::string context_pointer_;
};

}  // namespace

ReadResult read_document(std::string_view text, const ReadOptions& options) {
    ReadResult result;
    Document document;
    // Skip a UTF-8 byte order mark.
    if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
        static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
        text.remove_prefix(3);
    try {
        Reader reader(text, options, document, result.errors);
        reader.read_root();
    } catch (const SyntaxError& error) {
        result.errors.push_back(ReadError{error.position, error.pointer, error.message});
        return result;
    }
    result.document = std::move(document);
    return result;
}

}  // namespace asb::io::json
