// What HTML and XML escape alike: text made valid UTF-8, and the three characters that always
// become character references. Internal to asb_report (html_text.cpp, junit.cpp).
#pragma once

#include <string>
#include <string_view>

#include "report/detail.hpp"

namespace asb::report::detail {

// sanitize_utf8(text) with &, < and > as references; rest(c, out) appends any other character as
// the format wants it.
template <typename Rest>
std::string escape_markup(std::string_view text, Rest rest) {
    std::string out;
    for (char c : sanitize_utf8(text)) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            default:
                rest(c, out);
        }
    }
    return out;
}

}  // namespace asb::report::detail
