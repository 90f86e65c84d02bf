// A run's folder, reports/<run-id>/, through the run's whole life, so that nothing is lost:
//   open()    creates it exclusively (two runs started in the same millisecond get different
//             folders), writes results.json marked incomplete with no case, and points
//             reports/latest at it at once, so that even a SIGKILL leaves latest naming this run;
//   append()  adds each finished case to cases.jsonl (one JSON line, appended in one write and
//             flushed), so that a killed run keeps every case it finished;
//   finish()  writes results.json, summary.md, junit.xml and report.html of the whole run.
// read_run() reads a folder back, finishing the journal of a run that never reached finish().
#pragma once

#include <filesystem>
#include <string>

#include "report/report.hpp"
#include "result/run_result.hpp"

namespace asb::report {

class RunFolder {
  public:
    // `run.run_id` is the wanted id; a suffix "-2", "-3", ... is added while a folder of that name
    // exists, and run.run_id is updated to the id taken. Throws std::runtime_error when the reports
    // folder cannot be created or written (before any case has run).
    static RunFolder open(const std::filesystem::path& reports_dir, result::RunResult& run);

    void append(const result::CaseResult& case_result);
    // Writes every file of the finished (or interrupted) run; returns the folder.
    std::filesystem::path finish(const result::RunResult& run, const ReportFolderOptions& options = {});

    const std::filesystem::path& path() const { return folder_; }

  private:
    RunFolder(std::filesystem::path reports_dir, std::filesystem::path folder)
        : reports_dir_(std::move(reports_dir)), folder_(std::move(folder)) {}
    std::filesystem::path reports_dir_, folder_;
};

inline constexpr const char* journal_file_name = "cases.jsonl";

// The run in `folder` (or a results.json file): results.json, with the cases of its journal that
// results.json lacks (a run killed before it finished). Such a run stays complete = false. A
// journal's torn last line (a write the kill cut short) is dropped and counted in `dropped_lines`.
result::RunResult read_run(const std::filesystem::path& folder_or_file, size_t* dropped_lines = nullptr);

}  // namespace asb::report
