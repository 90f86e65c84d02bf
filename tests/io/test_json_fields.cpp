// The field descriptions of io/json_fields.hpp, read through io/json_cursor.hpp: one describe()
// writes and reads, errors name the JSON pointer, absent defaulted fields keep their default.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "io/json_cursor.hpp"
#include "io/json_fields.hpp"
#include "io/json_pointer.hpp"

namespace sample {

enum class Colour { red, green };

std::string_view colour_name(Colour c) {
    return c == Colour::red ? "red" : "green";
}
std::optional<Colour> colour_from_name(std::string_view name) {
    if (name == "red") return Colour::red;
    if (name == "green") return Colour::green;
    return std::nullopt;
}

struct Point {
    uint32_t x = 0;
    double weight = 0;
    bool operator==(const Point&) const = default;
};

struct Shape {
    std::string name;
    Colour colour = Colour::red;
    uint64_t size = 0;
    int level = 0;
    std::optional<double> area;
    std::vector<Point> points;
    std::map<std::string, std::vector<std::string>> tags;
    uint32_t added_later = 7;  // absent from older files
    Point anchor;
    bool operator==(const Shape&) const = default;
};

template <class V>
void describe(V& v, Point& p) {
    v.field("x", p.x);
    v.field("weight", p.weight);
}

// The anchor's second description: its x under another name.
struct AnchorFields {
    template <class V>
    void operator()(V& v, Point& p) const {
        v.field("ax", p.x);
    }
};

template <class V>
void describe(V& v, Shape& s) {
    v.field("name", s.name);
    v.named("colour", s.colour, colour_name, colour_from_name, "colour");
    v.field("size", s.size);
    v.field("level", s.level);
    v.field("area", s.area);
    v.field("points", s.points);
    v.field("tags", s.tags);
    v.defaulted("added_later", s.added_later);
    v.object("anchor", s.anchor, AnchorFields{});
}

}  // namespace sample

namespace {

using asb::io::json::PointerCursor;
using Json = PointerCursor::Json;
namespace fields = asb::io::fields;

sample::Shape full_shape() {
    sample::Shape s;
    s.name = "tri";
    s.colour = sample::Colour::green;
    s.size = 5'000'000'000ull;
    s.level = -3;
    s.area = std::numeric_limits<double>::infinity();
    s.points = {{1, 0.5}, {2, std::nan("")}};
    s.tags = {{"b", {"x", "y"}}, {"a/b", {}}};
    s.added_later = 9;
    s.anchor.x = 4;
    return s;
}

sample::Shape read_shape(const std::string& text) {
    const Json document = Json::parse(text);
    const std::string file = "shape.json";
    sample::Shape s;
    fields::read(PointerCursor(file, document), s);
    return s;
}

std::string read_error(const std::string& text) {
    try {
        read_shape(text);
    } catch (const asb::io::json::FieldError& error) {
        return error.what();
    }
    return "(no error)";
}

std::string full_text() {
    return fields::write<Json>(full_shape()).dump();
}

// full_text() with one member of the top object replaced (or erased when `value` is empty).
std::string edited(const std::string& key, const std::string& value) {
    Json document = Json::parse(full_text());
    if (value.empty())
        document.erase(key);
    else
        document[key] = Json::parse(value);
    return document.dump();
}

TEST(JsonFields, WritesInDescriptionOrder) {
    EXPECT_EQ(full_text(),
              "{\"name\":\"tri\",\"colour\":\"green\",\"size\":5000000000,\"level\":-3,\"area\":\"inf\","
              "\"points\":[{\"x\":1,\"weight\":0.5},{\"x\":2,\"weight\":\"nan\"}],"
              "\"tags\":{\"a/b\":[],\"b\":[\"x\",\"y\"]},\"added_later\":9,\"anchor\":{\"ax\":4}}");
}

TEST(JsonFields, EveryFieldRoundTrips) {
    sample::Shape back = read_shape(full_text());
    sample::Shape expected = full_shape();
    EXPECT_TRUE(std::isnan(back.points[1].weight));
    expected.points[1].weight = back.points[1].weight = 0;  // NaN != NaN
    EXPECT_EQ(back, expected);
    EXPECT_EQ(fields::write<Json>(read_shape(full_text())).dump(), full_text());
}

TEST(JsonFields, OptionalIsNullOrAbsentAndDefaultedKeepsItsDefault) {
    sample::Shape none = full_shape();
    none.area.reset();
    EXPECT_EQ(fields::write<Json>(none)["area"], nullptr);
    EXPECT_FALSE(read_shape(edited("area", "null")).area.has_value());
    EXPECT_FALSE(read_shape(edited("area", "")).area.has_value());
    EXPECT_EQ(read_shape(edited("added_later", "")).added_later, 7u);
    EXPECT_EQ(read_shape(edited("added_later", "null")).added_later, 7u);
}

TEST(JsonFields, UnknownMembersAreIgnored) {
    EXPECT_EQ(read_shape(edited("unheard_of", "[1]")).name, "tri");
}

TEST(JsonFields, ErrorsNameTheFileAndPointer) {
    EXPECT_EQ(read_error(edited("name", "")), "shape.json: /: missing required key \"name\"");
    EXPECT_EQ(read_error(edited("colour", "\"blue\"")), "shape.json: /colour: unknown colour \"blue\"");
    EXPECT_EQ(read_error(edited("size", "-1")),
              "shape.json: /size: expected an unsigned integer, got a negative integer");
    EXPECT_EQ(read_error(edited("level", "1.5")), "shape.json: /level: expected an integer, got number");
    EXPECT_EQ(read_error(edited("points", "[{\"x\":1,\"weight\":0},{\"x\":4294967296,\"weight\":0}]")),
              "shape.json: /points/1/x: value does not fit 32 bits");
    EXPECT_EQ(read_error(edited("points", "[{\"x\":1,\"weight\":\"lots\"}]")),
              "shape.json: /points/0/weight: expected a number or \"nan\", \"inf\", \"-inf\", got the string "
              "\"lots\"");
    EXPECT_EQ(read_error(edited("tags", "{\"a/b\":[3]}")),
              "shape.json: /tags/a~1b/0: expected a string, got unsigned integer");
    EXPECT_EQ(read_error(edited("anchor", "{\"x\":1}")), "shape.json: /anchor: missing required key \"ax\"");
    EXPECT_EQ(read_error(edited("points", "{}")), "shape.json: /points: expected an array, got object");
    EXPECT_EQ(read_error("[1]"), "shape.json: /: expected an object, got array");
}

TEST(JsonFields, VariantsWriteTheirAlternative) {
    using Exact = std::variant<uint64_t, double>;
    const std::map<std::string, Exact> values = {{"size", uint64_t{3}}, {"ratio", 0.5}};
    EXPECT_EQ(fields::write<Json>(values).dump(), "{\"ratio\":0.5,\"size\":3}");
}

}  // namespace
