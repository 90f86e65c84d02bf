#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/json_reader.hpp"

namespace {

using namespace asb::io;
using namespace asb::io::json;

constexpr NamedValue colours[] = {{"red", 1}, {"green", 2}, {"blue", 4}};

// A document and a collecting sink over it.
struct Collected {
    explicit Collected(std::string_view text) : document(*read_document(text).document) {}

    Value root() { return Value(sink, document.root, ""); }
    std::string messages() const {
        std::string out;
        for (const auto& p : problems)
            out += p.file + ":" + std::to_string(p.position.line) + ":" + std::to_string(p.position.column) +
                   ": " + (p.pointer.empty() ? "/" : p.pointer) + ": " + p.message + "\n";
        return out;
    }

    Document document;
    std::vector<Problem> problems;
    CollectingSink sink{"t.json", document, problems};
};

TEST(JsonReader, CollectsEveryProblemWithItsPlace) {
    Collected c("{\n  \"a\": \"x\",\n  \"b\": -1,\n  \"colr\": 1\n}");
    const Value root = c.root();
    const std::string_view keys[] = {"a", "b", "colour"};
    EXPECT_TRUE(root.object("the test object", keys));
    EXPECT_FALSE(root["a"].u32("a"));
    EXPECT_FALSE(root["b"].u32("b"));
    root.fail_at("/missing/deeper", "placed at the nearest ancestor");
    EXPECT_EQ(c.messages(),
              "t.json:4:3: /colr: unknown key \"colr\" in the test object; did you mean \"colour\"?\n"
              "t.json:2:8: /a: expected a (a non-negative integer), found the string \"x\"\n"
              "t.json:3:8: /b: b must be a non-negative integer, found the number -1\n"
              "t.json:1:1: /missing/deeper: placed at the nearest ancestor\n");
}

TEST(JsonReader, ThrowsAtTheFirstProblem) {
    const Json document = Json::parse(R"({"list": [1, "two"]})");
    ThrowingSink sink("r.json");
    const Value root(sink, document, "");
    try {
        root["list"].for_each_element("list (an array)", [](const Value& v) { v.u32("an element"); });
        FAIL() << "no exception";
    } catch (const FieldError& error) {
        EXPECT_STREQ(
            error.what(),
            "r.json: /list/1: expected an element (a non-negative integer), found the string \"two\"");
    }
}

TEST(JsonReader, IntegersHaveRanges) {
    Collected c(R"([3, 300, 4.0, 4.5, 5000000000])");
    const Value v = c.root();
    EXPECT_EQ(v[0].u32("m", 0, 255, "8 bits"), 3u);
    EXPECT_FALSE(v[1].u32("m", 0, 255, "8 bits"));
    EXPECT_EQ(v[2].u32("m"), 4u);
    EXPECT_FALSE(v[3].u32("m"));
    EXPECT_FALSE(v[4].u32("m"));
    EXPECT_EQ(v[4].unsigned_integer("wide", 0, UINT64_MAX), 5000000000u);
    EXPECT_FALSE(v[0].unsigned_integer("n", 4, 9));
    EXPECT_EQ(c.messages(),
              "t.json:1:5: /1: m must be at most 255 (8 bits), found 300\n"
              "t.json:1:15: /3: m must be a non-negative integer, found the number 4.5\n"
              "t.json:1:20: /4: m must be at most 4294967295 (32 bits), found 5000000000\n"
              "t.json:1:2: /0: n must be at least 4, found 3\n");
}

TEST(JsonReader, NumbersMayBeSpelledNonFinite) {
    Collected c(R"(["nan", "-inf", "huge", 1e39, 2])");
    const Value v = c.root();
    EXPECT_TRUE(std::isnan(*v[0].number("x", NonFinite::spelled)));
    EXPECT_EQ(v[1].number("x", NonFinite::spelled), -INFINITY);
    EXPECT_FALSE(v[0].number("x", NonFinite::rejected));
    EXPECT_FALSE(v[2].number("x", NonFinite::spelled));
    EXPECT_FALSE(v[3].float32("x", NonFinite::rejected));
    EXPECT_EQ(v[4].float32("x", NonFinite::rejected), 2.0f);
    EXPECT_EQ(
        c.messages(),
        "t.json:1:2: /0: expected x (a number), found the string \"nan\"\n"
        "t.json:1:17: /2: expected x (a number, or \"nan\", \"inf\", \"-inf\"), found the string \"huge\"\n"
        "t.json:1:25: /3: x 1e+39 is beyond the range of a 32-bit float (write \"inf\" if infinity is "
        "meant)\n");
}

TEST(JsonReader, NamesComeFromATable) {
    Collected c(
        R"({"one": "green", "bad": "gren", "list": ["red", "blue", "red"], "flags": ["red", "blue"]})");
    const Value v = c.root();
    EXPECT_EQ(v["one"].enumerator("colour", colours), 2u);
    EXPECT_FALSE(v["bad"].enumerator("colour", colours));
    EXPECT_FALSE(v["list"].enumerators("colour", colours));
    EXPECT_EQ(v["flags"].flag_bits("colour", colours), 5u);
    EXPECT_EQ(c.messages(),
              "t.json:1:25: /bad: unknown colour \"gren\"; did you mean \"green\"?\n"
              "t.json:1:57: /list/2: colour \"red\" is listed twice\n");
}

TEST(JsonReader, StringsBooleansArraysAndFloats) {
    Collected c(R"({"s": "text", "b": true, "n": null, "v": [1, 2, "three"]})");
    const Value v = c.root();
    EXPECT_EQ(v["s"].string("s"), "text");
    EXPECT_EQ(v["b"].boolean("b"), true);
    EXPECT_FALSE(v["n"].boolean("n"));
    EXPECT_FALSE(v["s"].array("s (an array)"));
    EXPECT_FALSE(v["v"].floats<3>("v", NonFinite::rejected));
    EXPECT_FALSE(v["v"].floats<2>("v", NonFinite::rejected));
    EXPECT_EQ(c.messages(),
              "t.json:1:31: /n: expected n (true or false), found null\n"
              "t.json:1:7: /s: expected s (an array), found the string \"text\"\n"
              "t.json:1:49: /v/2: expected component (a number), found the string \"three\"\n"
              "t.json:1:42: /v: expected v (an array of 2 numbers), found an array of 3 elements\n");
}

}  // namespace
