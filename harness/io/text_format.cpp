#include "io/text_format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace asb::io {

std::string format_number(double value, int significant_digits) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    std::ostringstream out;
    out.precision(significant_digits);
    out << value;
    return out.str();
}

std::string format_bytes(uint64_t bytes) {
    if (bytes < 1024) return std::to_string(bytes) + " B";
    static constexpr const char* units[] = {"KiB", "MiB", "GiB", "TiB"};
    double scaled = static_cast<double>(bytes) / 1024.0;
    std::size_t unit = 0;
    while (scaled >= 1024.0 && unit + 1 < std::size(units)) {
        scaled /= 1024.0;
        ++unit;
    }
    return format_number(scaled, 3) + " " + units[unit];
}

std::string hex_digits(uint64_t value, int min_digits) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string reversed;
    do {
        reversed += digits[value & 0xF];
        value >>= 4;
    } while (value != 0);
    while (static_cast<int>(reversed.size()) < min_digits) reversed += '0';
    return std::string(reversed.rbegin(), reversed.rend());
}

std::string hex_bytes(std::span<const uint8_t> bytes) {
    std::string out;
    out.reserve(2 * bytes.size());
    for (uint8_t byte : bytes) out += hex_digits(byte, 2);
    return out;
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
        }
        std::swap(previous, current);
    }
    return previous[b.size()];
}

}  // namespace

std::string quote_text(std::string_view text) {
    std::string out = "\"";
    for (char c : text.substr(0, 60)) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20)
            out += '?';
        else
            out += c;
    }
    if (text.size() > 60) out += "...";
    out += '"';
    return out;
}

std::string suggestion(std::string_view found, std::span<const std::string_view> candidates) {
    std::string_view best;
    std::size_t best_distance = std::numeric_limits<std::size_t>::max();
    for (auto candidate : candidates) {
        const std::size_t d = edit_distance(found, candidate);
        if (d < best_distance) {
            best_distance = d;
            best = candidate;
        }
    }
    const std::size_t allowed = std::max<std::size_t>(2, found.size() / 3);
    if (!best.empty() && best_distance <= allowed) return "; did you mean " + quote_text(best) + "?";
    std::string list;
    for (auto candidate : candidates) {
        if (!list.empty()) list += ", ";
        list += candidate;
    }
    return "; expected one of: " + list;
}

}  // namespace asb::io
