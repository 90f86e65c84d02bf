#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "report/report.hpp"
#include "sample_run.hpp"

namespace asb::report {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
}

class ReportFolder : public ::testing::Test {
  protected:
    void SetUp() override {
        reports_ = fs::temp_directory_path() /
                   ("asb_report_folder_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                    "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(reports_);
        options_.html.chartjs_path = reports_ / "no-chart.js";
    }
    void TearDown() override { fs::remove_all(reports_); }

    // Paths under reports_ whose name holds ".tmp" (left-over temporaries).
    std::vector<fs::path> temporaries() const {
        std::vector<fs::path> found;
        for (const auto& entry : fs::recursive_directory_iterator(reports_)) {
            if (entry.path().filename().string().find(".tmp") != std::string::npos)
                found.push_back(entry.path());
        }
        return found;
    }

    fs::path reports_;
    ReportFolderOptions options_;
};

TEST_F(ReportFolder, WritesTheFourFilesAndPointsLatestAtThem) {
    auto run = testing::make_full_run();
    run.complete = true;
    const auto folder = write_report_folder(reports_, run, options_);
    EXPECT_EQ(folder, reports_ / run.run_id);
    for (const char* name : {"results.json", "summary.md", "junit.xml", "report.html"}) {
        EXPECT_TRUE(fs::is_regular_file(folder / name)) << name;
        EXPECT_GT(fs::file_size(folder / name), 0u) << name;
    }
    testing::expect_same_run(run, results_from_json(read(folder / "results.json"), "results.json"));
    EXPECT_EQ(read(folder / "summary.md"), summary_markdown(run));
    EXPECT_EQ(read(folder / "junit.xml"), junit_xml(run));
    ASSERT_TRUE(fs::is_symlink(reports_ / "latest"));
    EXPECT_EQ(fs::read_symlink(reports_ / "latest"), fs::path(run.run_id));  // relative: the folder can move
    EXPECT_TRUE(fs::is_regular_file(reports_ / "latest" / "results.json"));
    EXPECT_TRUE(temporaries().empty());
}

TEST_F(ReportFolder, LatestMovesToTheNewestRunAndStaleTemporariesGo) {
    auto first = testing::make_full_run();
    write_report_folder(reports_, first, options_);
    std::ofstream(reports_ / "latest.tmp") << "left by an interrupted writer";
    auto second = first;
    second.run_id = "20240501-130000-llvmpipe";
    second.cases.pop_back();
    write_report_folder(reports_, second, options_);
    EXPECT_EQ(fs::read_symlink(reports_ / "latest"), fs::path(second.run_id));
    EXPECT_EQ(results_from_json(read(reports_ / "latest" / "results.json"), "latest").cases.size(), 2u);
    EXPECT_TRUE(fs::exists(reports_ / first.run_id / "results.json"));  // the older run stays
    EXPECT_TRUE(temporaries().empty());
}

TEST_F(ReportFolder, RewritingARunReplacesItsFiles) {
    auto run = testing::make_full_run();
    write_report_folder(reports_, run, options_);
    run.cases.resize(1);
    write_report_folder(reports_, run, options_);
    EXPECT_EQ(results_from_json(read(reports_ / run.run_id / "results.json"), "x").cases.size(), 1u);
    EXPECT_TRUE(temporaries().empty());
}

TEST_F(ReportFolder, IncompleteRunIsMarkedInEveryFile) {
    const auto run = testing::make_full_run();
    ASSERT_FALSE(run.complete);
    const auto folder = write_report_folder(reports_, run, options_);
    EXPECT_NE(read(folder / "results.json").find("\"complete\": false"), std::string::npos);
    EXPECT_NE(read(folder / "summary.md").find("INCOMPLETE RUN"), std::string::npos);
    EXPECT_NE(read(folder / "junit.xml").find("INCOMPLETE"), std::string::npos);
    EXPECT_NE(read(folder / "report.html").find("INCOMPLETE RUN"), std::string::npos);
}

TEST_F(ReportFolder, UnusableRunIdsAreRefused) {
    auto run = testing::make_full_run();
    for (const char* run_id : {"", ".", "..", "latest", "latest.tmp", "a/b"}) {
        run.run_id = run_id;
        EXPECT_THROW(write_report_folder(reports_, run, options_), std::runtime_error) << run_id;
    }
    EXPECT_FALSE(fs::exists(reports_ / "latest"));
}

TEST_F(ReportFolder, LatestThatIsAFolderIsReported) {
    fs::create_directories(reports_ / "latest" / "inside");
    try {
        write_report_folder(reports_, testing::make_full_run(), options_);
        FAIL() << "expected an error";
    } catch (const std::runtime_error& error) {
        EXPECT_NE(std::string(error.what()).find("cannot point"), std::string::npos) << error.what();
    }
    EXPECT_TRUE(fs::is_directory(reports_ / "latest" / "inside"));  // nothing of the user's is removed
    EXPECT_TRUE(temporaries().empty());
}

}  // namespace
}  // namespace asb::report
