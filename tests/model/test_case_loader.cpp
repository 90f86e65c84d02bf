#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/case_loader.hpp"
#include "load_messages.hpp"

namespace {

namespace fs = std::filesystem;
using namespace asb::model;

const fs::path test_dir = ASBENCH_MODEL_TEST_DIR;

// One expected diagnostic: "[@file-suffix ]line:column: /pointer: message substring".
struct Expected {
    std::string file_suffix;
    int line = 0;
    int column = 0;
    std::string pointer;
    std::string message;
};

Expected parse_expected(std::string line) {
    Expected e;
    if (line.rfind('@', 0) == 0) {
        const auto space = line.find(' ');
        e.file_suffix = line.substr(1, space - 1);
        line = line.substr(space + 1);
    }
    std::istringstream in(line);
    char colon = 0;
    in >> e.line >> colon >> e.column >> colon;
    in.get();  // space
    std::string rest;
    std::getline(in, rest);
    const auto separator = rest.find(": ");
    e.pointer = rest.substr(0, separator);
    if (e.pointer == "/") e.pointer.clear();
    e.message = rest.substr(separator + 2);
    return e;
}

bool matches(const Diagnostic& d, const Expected& e) {
    if (!e.file_suffix.empty() &&
        (d.file.size() < e.file_suffix.size() ||
         d.file.compare(d.file.size() - e.file_suffix.size(), e.file_suffix.size(), e.file_suffix) != 0))
        return false;
    if (e.file_suffix.empty() && d.file.find("/parts/") != std::string::npos) return false;
    return d.line == e.line && d.column == e.column && d.pointer == e.pointer &&
           d.message.find(e.message) != std::string::npos;
}

std::vector<fs::path> json_files(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

TEST(BadCases, CorpusIsLargeEnough) {
    EXPECT_GE(json_files(test_dir / "bad_cases").size(), 45u);
}

TEST(BadCases, EachFileGivesExactlyTheExpectedDiagnostics) {
    for (const auto& file : json_files(test_dir / "bad_cases")) {
        SCOPED_TRACE(file.filename().string());
        fs::path expected_file = file;
        expected_file.replace_extension(".expected");
        std::ifstream in(expected_file);
        ASSERT_TRUE(in) << "missing " << expected_file;
        std::vector<Expected> expected;
        for (std::string line; std::getline(in, line);)
            if (!line.empty()) expected.push_back(parse_expected(line));
        ASSERT_FALSE(expected.empty());
        const LoadResult result = load_case_file(file);
        EXPECT_FALSE(result.value);
        EXPECT_EQ(result.errors.size(), expected.size()) << all_messages(result);
        for (const auto& e : expected) {
            const bool found = std::any_of(result.errors.begin(), result.errors.end(),
                                           [&](const Diagnostic& d) { return matches(d, e); });
            EXPECT_TRUE(found) << "expected " << e.line << ":" << e.column << ": " << e.pointer << ": "
                               << e.message << "\ngot:\n"
                               << all_messages(result);
        }
    }
}

TEST(GoodCases, EveryGoodCaseLoads) {
    const auto files = json_files(test_dir / "good_cases");
    EXPECT_GE(files.size(), 3u);
    for (const auto& file : files) {
        const LoadResult result = load_case_file(file);
        EXPECT_TRUE(result.value) << all_messages(result);
        EXPECT_TRUE(result.errors.empty());
    }
}

TEST(Loader, MinimalCaseGetsDefaults) {
    const auto result = load_case_text(R"({
      "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
      "ray_batches": [{"rays": [{"origin": [0.2, 0.2, 1], "direction": [0, 0, -1]}]}]
    })",
                                       "dir/minimal.json", ".");
    ASSERT_TRUE(result.value) << all_messages(result);
    const Case& c = *result.value;
    EXPECT_EQ(c.name, "minimal");
    EXPECT_EQ(c.file, "dir/minimal.json");
    EXPECT_EQ(c.tier, Tier::quick);
    ASSERT_EQ(c.blases.size(), 1u);
    EXPECT_EQ(c.blases[0].name, "tri");
    EXPECT_EQ(c.blases[0].geometries, std::vector<std::string>{"tri"});
    EXPECT_EQ(c.blases[0].build_flags, build_flag::prefer_fast_trace);
    ASSERT_EQ(c.tlas.instances.size(), 1u);
    const auto& instance = std::get<Instance>(c.tlas.instances[0]);
    EXPECT_EQ(instance.blas, std::optional<std::string>("tri"));
    EXPECT_EQ(instance.transform, identity_3x4);
    EXPECT_EQ(instance.mask, 0xFFu);
    const auto& t = std::get<TriangleGeometry>(c.geometries[0].data);
    EXPECT_EQ(t.index_type, IndexType::none);
    ASSERT_EQ(c.ray_batches.size(), 1u);
    EXPECT_EQ(c.ray_batches[0].name, "batch0");
    const auto& rays = std::get<std::vector<Ray>>(c.ray_batches[0].rays);
    EXPECT_FLOAT_EQ(rays[0].tmax, 1e30f);
    EXPECT_EQ(c.sbt.hit_groups.size(), 1u);
    EXPECT_EQ(c.check.apis, std::vector<Api>{Api::pipeline});
}

TEST(Loader, TransformShorthandComposesTranslateRotateScale) {
    const auto result = load_case_text(R"({"name": "t",
      "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
      "tlas": {"instances": [{"transform": {"translate": [1, 2, 3], "rotate_degrees": [0, 0, 90], "scale": 2}}]}})",
                                       "t.json", ".");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& m = std::get<Instance>(result.value->tlas.instances[0]).transform;
    // Rz(90) * 2: x -> 2y, y -> -2x.
    const float expected[12] = {0, -2, 0, 1, 2, 0, 0, 2, 0, 0, 2, 3};
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(m[static_cast<std::size_t>(i)], expected[i], 1e-6) << i;
}

TEST(Loader, RotationOrderIsXThenYThenZ) {
    const auto result = load_case_text(R"({"name": "t",
      "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
      "tlas": {"instances": [{"transform": {"rotate_degrees": [90, 90, 0]}}]}})",
                                       "t.json", ".");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& m = std::get<Instance>(result.value->tlas.instances[0]).transform;
    // Ry(90) * Rx(90) applied to +y: Rx takes +y to +z, Ry takes +z to +x.
    EXPECT_NEAR(m[0 * 4 + 1], 1, 1e-6);
    EXPECT_NEAR(m[1 * 4 + 1], 0, 1e-6);
    EXPECT_NEAR(m[2 * 4 + 1], 0, 1e-6);
}

TEST(Loader, GeneratorDefaultsAreFilledFromTheTable) {
    const auto result = load_case_text(R"({"name": "g",
      "geometries": [{"name": "s", "generator": {"kind": "icosphere", "radius": 3, "seed": 7}}]})",
                                       "g.json", ".");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& call =
        std::get<GeneratorCall>(std::get<TriangleGeometry>(result.value->geometries[0].data).source);
    EXPECT_EQ(call.kind, "icosphere");
    EXPECT_EQ(call.seed, 7u);
    EXPECT_DOUBLE_EQ(call.params.at("radius"), 3.0);
    const GeneratorSpec* spec = find_generator(GeneratorUse::triangles, "icosphere");
    ASSERT_NE(spec, nullptr);
    for (const auto& p : spec->params) EXPECT_EQ(call.params.count(std::string(p.name)), 1u) << p.name;
}

TEST(Loader, MissingFileIsADiagnosticNotAThrow) {
    const auto result = load_case_file(test_dir / "no_such_case.json");
    EXPECT_FALSE(result.value);
    ASSERT_EQ(result.errors.size(), 1u);
    EXPECT_EQ(result.errors[0].line, 0);
    EXPECT_NE(format_diagnostic(result.errors[0])
                  .find("no_such_case.json: error: cannot read the case file: no such file"),
              std::string::npos);
}

TEST(Loader, FormatDiagnostic) {
    EXPECT_EQ(format_diagnostic(Diagnostic{"a.json", 3, 7, "/tlas/instances/3/transform", "bad"}),
              "a.json:3:7: error: /tlas/instances/3/transform: bad");
    EXPECT_EQ(format_diagnostic(Diagnostic{"a.json", 1, 1, "", "bad"}), "a.json:1:1: error: /: bad");
}

TEST(Loader, IncludedItemsComeFirstAndMeshPathsStayRelativeToTheCase) {
    const auto result = load_case_file(test_dir / "good_cases" / "included_scene.json");
    ASSERT_TRUE(result.value) << all_messages(result);
    const Case& c = *result.value;
    ASSERT_GE(c.geometries.size(), 2u);
    EXPECT_EQ(c.geometries[0].name, "shared_floor");
    ASSERT_GE(c.blases.size(), 1u);
    EXPECT_EQ(c.blases[0].name, "shared_floor_blas");
}

TEST(Loader, StructureOperationsAndLayoutsReachTheModel) {
    const auto result = load_case_file(test_dir / "good_cases" / "structure_operations.json");
    ASSERT_TRUE(result.value) << all_messages(result);
    const Case& c = *result.value;
    ASSERT_EQ(c.blases.size(), 1u);
    const StructureOps& b = c.blases[0].ops;
    EXPECT_TRUE(b.clone && b.create_generic && b.pointer_layout && b.update_out_of_place);
    EXPECT_TRUE(c.tlas.compact && c.tlas.serialize);
    EXPECT_TRUE(c.tlas.ops.clone && c.tlas.ops.create_generic && c.tlas.ops.pointer_layout);
    EXPECT_FALSE(c.tlas.ops.update_out_of_place);
    EXPECT_TRUE(b.shared_buffer && c.tlas.ops.shared_buffer);
    EXPECT_EQ(c.tlas.primitive_offset, 32u);
    EXPECT_TRUE(c.tlas.instances_written_late);
    // A transform-only update step: no positions, the new transform.
    ASSERT_EQ(c.blases[0].updates.size(), 2u);
    const GeometryUpdate& moved = c.blases[0].updates[1].geometries.at(0);
    EXPECT_TRUE(std::get<std::vector<Vec3>>(moved.change).empty());
    ASSERT_TRUE(moved.transform);
    EXPECT_FLOAT_EQ((*moved.transform)[11], -0.5f);
    // Frames: instance changes with only the given fields, after an optional motion.
    ASSERT_EQ(c.tlas.frames.size(), 2u);
    EXPECT_FALSE(c.tlas.frames[0].motion);
    const InstanceChange& change = c.tlas.frames[0].changes.at(0);
    EXPECT_EQ(change.custom_index, 5u);
    EXPECT_EQ(change.mask, 3u);
    EXPECT_EQ(change.blas, "animated");
    ASSERT_TRUE(change.transform);
    EXPECT_FLOAT_EQ((*change.transform)[3], 1.0f);
    EXPECT_TRUE(c.tlas.frames[1].motion);
    EXPECT_EQ(c.tlas.frames[1].changes.at(0).mask, 255u);
    EXPECT_FALSE(c.tlas.frames[1].changes.at(0).custom_index);
    EXPECT_EQ(c.check.timed, (std::vector<Metric>{Metric::compaction, Metric::copy, Metric::serialization}));
    // The defaults: nothing beyond the build.
    const auto plain = load_case_text(R"({"name": "p", "geometries": [{"name": "t", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}]})",
                                      "p.json", ".");
    ASSERT_TRUE(plain.value) << all_messages(plain);
    EXPECT_EQ(plain.value->blases.at(0).ops, StructureOps{});
    EXPECT_FALSE(plain.value->tlas.compact || plain.value->tlas.serialize);
    EXPECT_EQ(plain.value->tlas.ops, StructureOps{});
}

TEST(Loader, IncludeCycleIsReported) {
    const auto result = load_case_file(test_dir / "good_cases" / "parts" / "cycle_a.json.txt");
    // cycle_a includes cycle_b which includes cycle_a again.
    EXPECT_FALSE(result.value);
    EXPECT_NE(all_messages(result).find("include cycle"), std::string::npos) << all_messages(result);
}

TEST(Loader, AllowUpdateWithoutUpdatesIsFine) {
    const auto result = load_case_text(R"({"name": "u",
      "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}],
      "blases": [{"name": "b", "geometries": ["tri"], "build_flags": ["allow_update"]}],
      "tlas": {"build_flags": ["allow_update"], "instances": [{"blas": "b"}]}})",
                                       "u.json", ".");
    EXPECT_TRUE(result.value) << all_messages(result);
}

// "$schema" is for editors: any string is accepted and changes nothing; anything else is an
// error at its value, like every other wrong type.
TEST(Loader, SchemaReferenceIsAcceptedAndIgnored) {
    const std::string body = R"("name": "s",
      "geometries": [{"name": "tri", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}]})";
    const auto with = load_case_text("{\"$schema\": \"../schema.json\", " + body, "s.json", ".");
    const auto without = load_case_text("{" + body, "s.json", ".");
    ASSERT_TRUE(with.value) << all_messages(with);
    ASSERT_TRUE(without.value) << all_messages(without);
    EXPECT_TRUE(*with.value == *without.value);

    const auto wrong = load_case_text("{\n  \"$schema\": true,\n  " + body, "s.json", ".");
    EXPECT_FALSE(wrong.value);
    ASSERT_EQ(wrong.errors.size(), 1u) << all_messages(wrong);
    EXPECT_EQ(format_diagnostic(wrong.errors[0]),
              "s.json:2:14: error: /$schema: expected the $schema reference (a string), found true");
}

TEST(Loader, GarbageNeverThrows) {
    const std::string inputs[] = {"\x00\x01",
                                  "{\"geometries\": [{}]}",
                                  "[]",
                                  "null",
                                  "{\"tlas\": []}",
                                  "{\"geometries\": [{\"name\": \"a\", \"boxes\": 3}]}",
                                  "{\"ray_batches\": [{\"generator\": {\"kind\": 5}}]}"};
    for (const auto& text : inputs) {
        const auto result = load_case_text(text, "x.json", ".");
        EXPECT_FALSE(result.value) << text;
        EXPECT_FALSE(result.errors.empty()) << text;
        for (const auto& d : result.errors) EXPECT_GE(d.line, 1) << format_diagnostic(d);
    }
}

}  // namespace
