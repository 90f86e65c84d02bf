#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string_view>

#include "io/json_pointer.hpp"
#include "io/text_format.hpp"

namespace {

using namespace asb::io;

TEST(TextFormat, NumbersHaveTheRequestedSignificantDigits) {
    EXPECT_EQ(format_number(0.1), "0.1");
    EXPECT_EQ(format_number(1.0 / 3.0), "0.333333333");
    EXPECT_EQ(format_number(1.0 / 3.0, 17), "0.33333333333333331");
    EXPECT_EQ(format_number(1e30), "1e+30");
    EXPECT_EQ(format_number(-2), "-2");
}

TEST(TextFormat, NonFiniteNumbersUseTheJsonSpellings) {
    EXPECT_EQ(format_number(std::numeric_limits<double>::quiet_NaN()), "nan");
    EXPECT_EQ(format_number(-std::numeric_limits<double>::quiet_NaN(), 17), "nan");
    EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
    EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(TextFormat, Hex) {
    EXPECT_EQ(hex_digits(0), "0");
    EXPECT_EQ(hex_digits(0x1f), "1f");
    EXPECT_EQ(hex_digits(0x1f, 2), "1f");
    EXPECT_EQ(hex_digits(7, 2), "07");
    EXPECT_EQ(hex_digits(0xdeadbeefcafef00dull, 16), "deadbeefcafef00d");
    EXPECT_EQ(hex_digits(0xab, 16), "00000000000000ab");
    const uint8_t bytes[] = {0x00, 0x11, 0xab, 0xff};
    EXPECT_EQ(hex_bytes(bytes), "0011abff");
    EXPECT_EQ(hex_bytes({}), "");
}

TEST(TextFormat, QuoteTextEscapesAndShortens) {
    EXPECT_EQ(quote_text("a\"b\\c\n"), "\"a\\\"b\\\\c?\"");
    EXPECT_EQ(quote_text(std::string(70, 'x')), "\"" + std::string(60, 'x') + "...\"");
}

TEST(TextFormat, SuggestionPicksACloseCandidateOrListsThemAll) {
    const std::string_view candidates[] = {"positions", "generator", "mesh"};
    EXPECT_EQ(suggestion("postions", candidates), "; did you mean \"positions\"?");
    EXPECT_EQ(suggestion("zzzzzzzz", candidates), "; expected one of: positions, generator, mesh");
}

TEST(JsonPointer, TokensAreEscaped) {
    using namespace asb::io::json;
    EXPECT_EQ(escape_pointer_token("a/b~c"), "a~1b~0c");
    EXPECT_EQ(child_pointer("", "cases"), "/cases");
    EXPECT_EQ(child_pointer("/cases", "tri/basic"), "/cases/tri~1basic");
    EXPECT_EQ(child_pointer("/cases", std::size_t{3}), "/cases/3");
}

TEST(JsonPointer, FieldErrorNamesFileAndPointer) {
    using asb::io::json::FieldError;
    EXPECT_STREQ(FieldError("a.json", "/x/0", "bad").what(), "a.json: /x/0: bad");
    EXPECT_STREQ(FieldError("a.json", "", "bad").what(), "a.json: /: bad");
}

}  // namespace
