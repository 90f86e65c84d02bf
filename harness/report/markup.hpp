// What HTML and XML escape alike: the three characters that always become character references.
// Internal to asb_report (html_text.cpp, junit.cpp).
#pragma once

#include <string>

namespace asb::report::detail {

// Appends the reference for &, < or > to out and answers true; false (nothing appended) otherwise.
inline bool append_markup_reference(char c, std::string& out) {
    switch (c) {
        case '&':
            out += "&amp;";
            return true;
        case '<':
            out += "&lt;";
            return true;
        case '>':
            out += "&gt;";
            return true;
        default:
            return false;
    }
}

}  // namespace asb::report::detail
