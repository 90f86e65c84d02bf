// Big inline arrays read packed (io/json_document.hpp): the values the DOM would hold, and every
// problem in them at its own line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/json_document.hpp"
#include "model/case_loader.hpp"
#include "load_messages.hpp"

namespace {

using namespace asb::model;

std::string big_positions(std::size_t vertices, std::size_t bad_vertex, const std::string& bad_value) {
    std::string text = "{\"name\": \"p\", \"geometries\": [{\"name\": \"t\", \"positions\": [\n";
    for (std::size_t v = 0; v < vertices; ++v) {
        text += v ? ",\n" : "";
        text += v == bad_vertex ? "  [1, " + bad_value + ", -0.0]" : "  [\"nan\", 0.5, " + std::to_string(v) + "]";
    }
    return text + "]}],\n \"ray_batches\": [{\"generator\": {\"kind\": \"ortho_grid\"}}]}";
}

TEST(PackedArrays, ReadAsTheDomReadsThem) {
    const std::string text = big_positions(600, 7, "2.5e3");
    auto dom = asb::io::json::read_document(text);
    auto packed = asb::io::json::read_document(text, {.pack_numeric_arrays_from = 1024});
    ASSERT_TRUE(dom.document && packed.document);
    const auto& positions = packed.document->root["geometries"][0]["positions"];
    const auto* array = asb::io::json::packed_array_of(positions);
    ASSERT_NE(array, nullptr);
    EXPECT_EQ(array->rows, 600u);
    EXPECT_EQ(array->width, 3u);
    const auto& expected = dom.document->root["geometries"][0]["positions"];
    for (std::size_t i = 0; i < 600; ++i) EXPECT_EQ(array->element(i).dump(), expected[i].dump()) << i;
    EXPECT_EQ(packed.document->position_of("/geometries/0/positions/7/2"),
              dom.document->position_of("/geometries/0/positions/7/2"));
    EXPECT_EQ(packed.document->position_of("/geometries/0/positions/599"),
              dom.document->position_of("/geometries/0/positions/599"));
    // Fewer numbers than the threshold, or anything but numbers: the DOM as before.
    auto small = asb::io::json::read_document(text, {.pack_numeric_arrays_from = 5000});
    EXPECT_EQ(asb::io::json::packed_array_of(small.document->root["geometries"][0]["positions"]), nullptr);
    auto mixed = asb::io::json::read_document(big_positions(600, 7, "[1]"), {.pack_numeric_arrays_from = 10});
    EXPECT_EQ(asb::io::json::packed_array_of(mixed.document->root["geometries"][0]["positions"]), nullptr);
}

TEST(PackedArrays, ProblemsKeepTheirPlace) {
    // Vertex 900 is on line 902; its second number starts at column 7.
    auto result = load_case_text(big_positions(1000, 900, "1e39"), "big.json", ".");
    ASSERT_FALSE(result.value);
    EXPECT_NE(all_messages(result).find("big.json:902:7: error: /geometries/0/positions/900/1: component 1e+39 is "
                                        "beyond the range of a 32-bit float"),
              std::string::npos)
        << all_messages(result);
    // A syntax error inside a big array is found where it is, as without packing.
    result = load_case_text(big_positions(1000, 900, "1.2.3"), "big.json", ".");
    ASSERT_FALSE(result.value);
    EXPECT_NE(all_messages(result).find("big.json:902:10: error:"), std::string::npos) << all_messages(result);
}

TEST(PackedArrays, BigInlineGeometryLoads) {
    auto result = load_case_text(big_positions(1200, 5, "7"), "big.json", ".");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& t = std::get<TriangleGeometry>(result.value->geometries[0].data);
    const auto& positions = std::get<InlineTriangles>(t.source).positions;
    ASSERT_EQ(positions.size(), 1200u);
    EXPECT_EQ(positions[5][1], 7.0f);
    EXPECT_TRUE(std::signbit(positions[5][2]));
    EXPECT_TRUE(std::isnan(positions[6][0]));
    EXPECT_EQ(positions[1199][2], 1199.0f);
}

}  // namespace
