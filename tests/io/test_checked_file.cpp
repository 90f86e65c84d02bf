// Cache entries (io/checked_file): an entry reads back only when it is whole and answers its key;
// a damaged byte anywhere, the key included, is a problem named by path, also for `cache verify`,
// which checks entries without knowing their keys.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

#include "io/checked_file.hpp"

namespace asb::io {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const fs::path& p, const std::string& b) {
    std::ofstream(p, std::ios::binary) << b;
}

class CheckedFile : public ::testing::Test {
protected:
    void SetUp() override {
        // One folder per test and process: ctest runs these tests as parallel processes.
        dir_ = fs::path(::testing::TempDir()) /
               ("asbench-checked-file-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                "-" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        path_ = dir_ / (key_.hex() + ".bin");  // entries are named for their key
        write_checked_file(path_, "test-format", key_, payload_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_, path_;
    const Digest key_{0x0123456789abcdefull, 0xfedcba9876543210ull};
    const std::string payload_ = std::string(1000, 'x') + "the reference's answers";
};

TEST_F(CheckedFile, AWholeEntryReadsBack) {
    const CheckedRead read = read_checked_file(path_, "test-format", key_);
    ASSERT_TRUE(read.payload) << read.problem;
    EXPECT_EQ(*read.payload, payload_);
    EXPECT_EQ(check_file(path_, "test-format"), "");
}

TEST_F(CheckedFile, AnotherKeyOrFormatIsAProblem) {
    EXPECT_FALSE(read_checked_file(path_, "test-format", Digest{1, 2}).payload);
    EXPECT_FALSE(read_checked_file(path_, "other-format", key_).payload);
    EXPECT_TRUE(read_checked_file(dir_ / "absent.bin", "test-format", key_).absent);
}

TEST_F(CheckedFile, EveryDamagedByteIsFound) {
    const std::string whole = bytes_of(path_);
    // Every byte of the header (the key among them) and a sample of the payload's.
    for (size_t at = 0; at < whole.size(); at += at < 96 ? 1 : 97) {
        std::string damaged = whole;
        damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
        write_bytes(path_, damaged);
        const CheckedRead read = read_checked_file(path_, "test-format", key_);
        EXPECT_FALSE(read.payload) << "byte " << at;
        EXPECT_NE(read.problem.find(path_.string()), std::string::npos) << read.problem;
        EXPECT_NE(check_file(path_, "test-format"), "") << "cache verify misses byte " << at;
    }
    write_bytes(path_, whole.substr(0, whole.size() - 1));
    EXPECT_NE(check_file(path_, "test-format"), "") << "truncated";
}

}  // namespace
}  // namespace asb::io
