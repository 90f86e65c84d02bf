// One JSON spelling of a double for every file asbench writes and reads back (results.json,
// baselines): a JSON number when finite, else the string "nan", "inf" or "-inf", which a JSON
// number cannot hold. Header only and generic in the JSON type, so asb_io needs no JSON library.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

namespace asb::io {

template <typename Json>
Json double_to_json(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    return value;
}

// The double a string written by double_to_json spells; nullopt for any other string.
inline std::optional<double> double_from_json_string(std::string_view text) {
    if (text == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (text == "inf") return std::numeric_limits<double>::infinity();
    if (text == "-inf") return -std::numeric_limits<double>::infinity();
    return std::nullopt;
}

}  // namespace asb::io
