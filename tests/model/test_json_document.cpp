#include <gtest/gtest.h>

#include "model/json_document.hpp"

namespace {

using asb::model::json::read_document;
using asb::model::json::TextPosition;

TextPosition at(int line, int column) {
    return TextPosition{line, column};
}

TEST(JsonDocument, RecordsValueAndKeyPositionsOnOneLine) {
    auto result = read_document(R"({"a": 1, "bb": [true, null]})");
    ASSERT_TRUE(result.document);
    ASSERT_TRUE(result.errors.empty());
    const auto& doc = *result.document;
    EXPECT_EQ(doc.value_positions.at(""), at(1, 1));
    EXPECT_EQ(doc.key_positions.at("/a"), at(1, 2));
    EXPECT_EQ(doc.value_positions.at("/a"), at(1, 7));
    EXPECT_EQ(doc.key_positions.at("/bb"), at(1, 10));
    EXPECT_EQ(doc.value_positions.at("/bb"), at(1, 16));
    EXPECT_EQ(doc.value_positions.at("/bb/0"), at(1, 17));
    EXPECT_EQ(doc.value_positions.at("/bb/1"), at(1, 23));
    EXPECT_EQ(doc.root["bb"][0], true);
}

TEST(JsonDocument, MultiLineNestedArrays) {
    const char* text =
        "{\n"
        "  \"m\": [\n"
        "    [1, 2],\n"
        "\t[3, [4,\n"
        "       5]]\n"
        "  ]\n"
        "}";
    auto result = read_document(text);
    ASSERT_TRUE(result.document);
    const auto& doc = *result.document;
    EXPECT_EQ(doc.value_positions.at("/m"), at(2, 8));
    EXPECT_EQ(doc.value_positions.at("/m/0"), at(3, 5));
    EXPECT_EQ(doc.value_positions.at("/m/0/1"), at(3, 9));
    EXPECT_EQ(doc.value_positions.at("/m/1"), at(4, 2));
    EXPECT_EQ(doc.value_positions.at("/m/1/1/0"), at(4, 7));
    EXPECT_EQ(doc.value_positions.at("/m/1/1/1"), at(5, 8));
    EXPECT_EQ(doc.root["m"][1][1][1], 5);
}

TEST(JsonDocument, ColumnsCountCodePointsAndEscapesDecode) {
    // "é" is two bytes, "€" three; \u00e9 and a surrogate pair decode to UTF-8.
    auto result = read_document("{\"k\u00e9\": \"\u20ac\", \"x\": \"\\u00e9\\ud83d\\ude00\", \"y\": 2}");
    ASSERT_TRUE(result.document) << result.errors.at(0).message;
    const auto& doc = *result.document;
    EXPECT_EQ(doc.value_positions.at("/k\u00e9"), at(1, 8));
    EXPECT_EQ(doc.key_positions.at("/x"), at(1, 13));
    EXPECT_EQ(doc.value_positions.at("/y"), at(1, 45));
    EXPECT_EQ(doc.root["x"].get<std::string>(), "\u00e9\U0001F600");
}

TEST(JsonDocument, PointerTokensAreEscaped) {
    auto result = read_document(R"({"a/b": {"c~d": 1}})");
    ASSERT_TRUE(result.document);
    EXPECT_EQ(result.document->value_positions.at("/a~1b/c~0d"), at(1, 17));
}

TEST(JsonDocument, PositionOfFallsBackToAncestor) {
    auto result = read_document("{\n  \"a\": {\"b\": 1}\n}");
    ASSERT_TRUE(result.document);
    EXPECT_EQ(result.document->position_of("/a/missing/deeper"), at(2, 8));
    EXPECT_EQ(result.document->key_position_of("/a/b"), at(2, 9));
}

TEST(JsonDocument, NumbersKeepIntegerKinds) {
    auto result = read_document(R"([0, -3, 18446744073709551615, 1.5, 2e3, -0.0, 1e-400])");
    ASSERT_TRUE(result.document);
    const auto& a = result.document->root;
    EXPECT_TRUE(a[0].is_number_unsigned());
    EXPECT_TRUE(a[1].is_number_integer());
    EXPECT_EQ(a[2].get<uint64_t>(), 18446744073709551615ull);
    EXPECT_DOUBLE_EQ(a[3].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(a[4].get<double>(), 2000.0);
    EXPECT_DOUBLE_EQ(a[6].get<double>(), 0.0);
}

struct BadText {
    const char* text;
    int line;
    int column;
    const char* message;
};

class JsonDocumentErrors : public ::testing::TestWithParam<BadText> {};

TEST_P(JsonDocumentErrors, ReportsOnePreciseError) {
    const auto& bad = GetParam();
    auto result = read_document(bad.text);
    EXPECT_FALSE(result.document);
    ASSERT_EQ(result.errors.size(), 1u);
    EXPECT_EQ(result.errors[0].position, at(bad.line, bad.column)) << result.errors[0].message;
    EXPECT_NE(result.errors[0].message.find(bad.message), std::string::npos) << result.errors[0].message;
}

INSTANTIATE_TEST_SUITE_P(
    Syntax, JsonDocumentErrors,
    ::testing::Values(
        BadText{"", 1, 1, "found end of file"}, BadText{"{\"a\": 1,}", 1, 9, "trailing comma"},
        BadText{"[1 2]", 1, 4, "expected ',' or ']'"}, BadText{"{\"a\" 1}", 1, 6, "expected ':'"},
        BadText{"{\n  \"a\": tru\n}", 2, 8, "literals are true, false and null"},
        BadText{"[01]", 1, 2, "leading zeros"}, BadText{"[1.]", 1, 4, "digit after '.'"},
        BadText{"[-]", 1, 3, "digit after '-'"}, BadText{"[1e999]", 1, 2, "out of range"},
        BadText{"{\"a\": 1} x", 1, 10, "expected end of file"},
        BadText{"[\"abc", 1, 2, "unterminated string"}, BadText{"[\"a\\qb\"]", 1, 4, "invalid escape"},
        BadText{"[\"\\ud800x\"]", 1, 3, "high surrogate"}, BadText{"[\"\\udc00\"]", 1, 3, "low surrogate"},
        BadText{"[\"a\tb\"]", 1, 4, "control character"}, BadText{"[\"\xff\"]", 1, 3, "invalid UTF-8"},
        BadText{"[\"\xc3\"]", 1, 3, "UTF-8"}, BadText{"/* x */ {}", 1, 1, "comments are not allowed"},
        BadText{"{\n  \"a\": [1,\n", 2, 8, "'[' is never closed"}, BadText{"['a']", 1, 2, "double quotes"}));

TEST(JsonDocument, DuplicateKeysAreErrorsButParsingGoesOn) {
    auto result = read_document("{\"a\": 1,\n \"b\": {\"c\": 1, \"c\": 2},\n \"a\": [3]}");
    ASSERT_TRUE(result.document);
    ASSERT_EQ(result.errors.size(), 2u);
    EXPECT_EQ(result.errors[0].pointer, "/b/c");
    EXPECT_EQ(result.errors[0].position, at(2, 16));
    EXPECT_EQ(result.errors[1].pointer, "/a");
    EXPECT_EQ(result.errors[1].position, at(3, 2));
    EXPECT_NE(result.errors[1].message.find("first defined at line 1, column 2"), std::string::npos);
    EXPECT_EQ(result.document->root["a"], 1);  // the first definition is kept
    EXPECT_EQ(result.document->value_positions.at("/a"), at(1, 7));
}

TEST(JsonDocument, DeepNestingIsAnErrorNotACrash) {
    std::string deep(100000, '[');
    auto result = read_document(deep);
    EXPECT_FALSE(result.document);
    ASSERT_EQ(result.errors.size(), 1u);
    EXPECT_NE(result.errors[0].message.find("nesting deeper"), std::string::npos);
}

TEST(JsonDocument, ByteOrderMarkIsSkipped) {
    auto result = read_document("\xEF\xBB\xBF{\"a\": 1}");
    ASSERT_TRUE(result.document);
    EXPECT_EQ(result.document->value_positions.at("/a"), at(1, 7));
}

}  // namespace
