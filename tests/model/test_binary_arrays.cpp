// Rays, positions and indices read from binary files (.npy and raw), and the problems a bad file
// gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "model/binary_array.hpp"
#include "model/case_loader.hpp"
#include "load_messages.hpp"

namespace {

namespace fs = std::filesystem;
using namespace asb::model;

std::string bytes_of(const void* data, std::size_t size) {
    return std::string(static_cast<const char*>(data), size);
}

// A version 1.0 .npy file of `data`.
std::string npy(std::string_view descr, const std::string& shape, const std::string& data) {
    std::string header = "{'descr': '" + std::string(descr) + "', 'fortran_order': False, 'shape': " + shape + ", }";
    while ((10 + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    const auto length = static_cast<uint16_t>(header.size());
    return std::string("\x93NUMPY\x01\x00", 8) + bytes_of(&length, 2) + header + data;
}

std::string sha(const std::string& bytes) {
    return binary::sha256_hex(std::as_bytes(std::span(bytes.data(), bytes.size())));
}

class BinaryArrays : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("asbench-binary-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    void write(const std::string& name, const std::string& bytes) {
        std::ofstream(dir_ / name, std::ios::binary) << bytes;
    }
    LoadResult load(const std::string& case_text) {
        write("case.json", case_text);
        return load_case_file(dir_ / "case.json");
    }
    // A case of one triangle and one batch whose "rays" is `rays`.
    LoadResult load_rays(const std::string& rays, const std::string& batch_extra = "") {
        return load(R"({"name": "b", "geometries": [{"name": "t", "positions": [[-1,-1,0],[1,-1,0],[0,1,0]]}],
 "ray_batches": [{"rays": )" + rays + batch_extra + "}]}");
    }

    fs::path dir_;
};

std::vector<float> ray_rows() {
    // origin, direction, tmin, tmax of two rays
    return {0, 0, 1, 0, 0, -1, 0.5f, 7, 0.25f, -0.5f, 2, 0, 0, -1, 0, 100};
}

TEST_F(BinaryArrays, NpyRaysWithTminTmax) {
    const auto rows = ray_rows();
    const std::string file = npy("<f4", "(2, 8)", bytes_of(rows.data(), rows.size() * 4));
    write("rays.npy", file);
    auto result = load_rays(R"({"file": "rays.npy", "sha256": ")" + sha(file) + "\"}");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& rays = std::get<std::vector<Ray>>(result.value->ray_batches[0].rays);
    ASSERT_EQ(rays.size(), 2u);
    EXPECT_EQ(rays[1].origin, (Vec3{0.25f, -0.5f, 2}));
    EXPECT_EQ(rays[1].direction, (Vec3{0, 0, -1}));
    EXPECT_EQ(rays[0].tmin, 0.5f);
    EXPECT_EQ(rays[0].tmax, 7.0f);
    EXPECT_EQ(rays[1].tmax, 100.0f);
}

TEST_F(BinaryArrays, RawRaysOfSixTakeTheBatchTminTmax) {
    const std::vector<float> rows = {0, 0, 1, 0, 0, -1};
    const std::string file = bytes_of(rows.data(), rows.size() * 4);
    write("rays.bin", file);
    auto result = load_rays(R"({"file": "rays.bin", "dtype": "float32", "shape": [1, 6], "xxh3_128": ")" +
                                binary::xxh3_128_hex(std::as_bytes(std::span(file.data(), file.size()))) + "\"}",
                            R"(, "tmin": 0.125, "tmax": 3)");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& rays = std::get<std::vector<Ray>>(result.value->ray_batches[0].rays);
    ASSERT_EQ(rays.size(), 1u);
    EXPECT_EQ(rays[0].tmin, 0.125f);
    EXPECT_EQ(rays[0].tmax, 3.0f);
}

TEST_F(BinaryArrays, PositionsAndUint16Indices) {
    const std::vector<float> positions = {-1, -1, 0, 1, -1, 0, 0, 1, 0, 0, 0, -0.0f};
    const std::vector<uint16_t> indices = {0, 1, 2, 3, 1, 2};
    const std::string p = npy("<f4", "(4, 3)", bytes_of(positions.data(), 48));
    const std::string i = npy("<u2", "(6,)", bytes_of(indices.data(), 12));
    write("p.npy", p);
    write("i.npy", i);
    auto result = load(R"({"name": "g", "geometries": [{"name": "t", "index_type": "uint16",
  "positions": {"file": "p.npy", "sha256": ")" + sha(p) + R"("},
  "indices": {"file": "i.npy", "dtype": "uint16", "shape": [6], "sha256": ")" + sha(i) + R"("}}],
 "ray_batches": [{"generator": {"kind": "ortho_grid"}}]})");
    ASSERT_TRUE(result.value) << all_messages(result);
    const auto& t = std::get<TriangleGeometry>(result.value->geometries[0].data);
    const auto& data = std::get<InlineTriangles>(t.source);
    ASSERT_EQ(data.positions.size(), 4u);
    EXPECT_TRUE(std::signbit(data.positions[3][2])) << "the bytes are kept: -0 stays -0";
    EXPECT_EQ(data.indices, (std::vector<uint32_t>{0, 1, 2, 3, 1, 2}));
}

// Each bad file: exit-2 diagnostics naming the case file, the JSON path and the binary file.
struct BadFile {
    std::string name, file_bytes, reference, message;
};

TEST_F(BinaryArrays, BadFilesAreNamed) {
    const auto rows = ray_rows();
    const std::string good = npy("<f4", "(2, 8)", bytes_of(rows.data(), rows.size() * 4));
    const std::string short_file = good.substr(0, good.size() - 4);
    const std::string as_u4 = npy("<u4", "(2, 8)", bytes_of(rows.data(), rows.size() * 4));
    const std::string wide = npy("<f4", "(4, 4)", bytes_of(rows.data(), rows.size() * 4));
    const std::string f8 = npy("<f8", "(1, 8)", bytes_of(rows.data(), rows.size() * 4));
    std::vector<float> zero_direction = rows;
    zero_direction[11] = zero_direction[12] = zero_direction[13] = 0;
    const std::string bad_ray = npy("<f4", "(2, 8)", bytes_of(zero_direction.data(), rows.size() * 4));
    const auto ref = [](const std::string& file, const std::string& bytes, const std::string& extra = "") {
        return R"({"file": ")" + file + R"(", "sha256": ")" + sha(bytes) + "\"" + extra + "}";
    };
    const std::vector<BadFile> cases = {
        {"", "", ref("absent.npy", good), "binary file absent.npy: no such file"},
        {"s.npy", short_file, ref("s.npy", short_file), "binary file s.npy: short: 188 bytes, where shape (2, 8) of float32 needs 192 (with the 128-byte header)"},
        {"u.npy", as_u4, ref("u.npy", as_u4), "binary file u.npy: rays must be float32, the file holds uint32"},
        {"w.npy", wide, ref("w.npy", wide), "binary file w.npy: rays must have shape (N, 6) or (N, 8), the file holds (4, 4)"},
        {"d.npy", f8, ref("d.npy", f8), "binary file d.npy: dtype '<f8' (float64; write it as float32"},
        {"c.npy", good, ref("c.npy", good + "x"), "binary file c.npy: sha256 checksum mismatch: the case says"},
        {"r.npy", bad_ray, ref("r.npy", bad_ray), "binary file r.npy: 1 invalid ray (row 1: the ray direction is zero"},
        {"g.npy", good, ref("g.npy", good, R"(, "shape": [2, 6])"), "binary file g.npy: the case says shape (2, 6), the file holds (2, 8)"},
        {"raw.bin", good, ref("raw.bin", good), "binary file raw.bin: a raw binary file (not .npy) needs \"dtype\" and \"shape\""},
    };
    for (const auto& c : cases) {
        if (!c.name.empty()) write(c.name, c.file_bytes);
        auto result = load_rays(c.reference);
        ASSERT_FALSE(result.value) << c.message;
        const std::string messages = all_messages(result);
        EXPECT_NE(messages.find("case.json:2:27: error: /ray_batches/0/rays: " + c.message), std::string::npos)
            << messages;
    }
}

TEST_F(BinaryArrays, ReferenceNeedsOneChecksum) {
    auto result = load_rays(R"({"file": "rays.npy"})");
    ASSERT_FALSE(result.value);
    EXPECT_NE(all_messages(result).find("needs exactly one checksum of the file"), std::string::npos)
        << all_messages(result);
    result = load_rays(R"({"file": "rays.npy", "sha256": "ABC"})");
    EXPECT_NE(all_messages(result).find("/ray_batches/0/rays/sha256: expected 64 lower-case hex digits"),
              std::string::npos)
        << all_messages(result);
}

TEST(Checksums, KnownAnswers) {
    const std::string abc = "abc";
    EXPECT_EQ(binary::sha256_hex(std::as_bytes(std::span(abc.data(), abc.size()))),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
