// Progress while a run goes: one updating line on a terminal, plain lines otherwise, and a final
// summary table. The clock is injected so that tests see exact output.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "result/run_result.hpp"

namespace asb::report {

enum class Verbosity { quiet, normal, verbose };

class ProgressReporter {
  public:
    // Seconds on a monotonic clock; only differences are used.
    using Clock = std::function<double()>;

    // The default clock is std::chrono::steady_clock. `out` is not owned and must outlive the reporter.
    ProgressReporter(std::FILE* out, bool is_terminal, Verbosity verbosity, Clock clock = {});

    // `index` counts from 0; `total` is the number of cases in the run.
    void case_started(const std::string& name, std::size_t index, std::size_t total);
    void case_finished(const result::CaseResult& case_result);

    // Redraws the progress line (elapsed time moves on) on a terminal; does nothing otherwise.
    void refresh();

    // Clears the progress line and prints the summary table (case, verdict, key metrics; quiet: only
    // the cases that did not pass), the verdict counts, and where the report is (when not empty).
    void finish(const result::RunResult& run, const std::filesystem::path& report_location);

  private:
    void write(const std::string& text);
    void clear_line();
    void draw_line();
    double elapsed() const;

    std::FILE* out_;
    bool is_terminal_;
    Verbosity verbosity_;
    Clock clock_;
    double start_ = 0;
    std::size_t total_ = 0;
    std::size_t finished_ = 0;
    std::string current_;
    double last_finish_ = 0;  // elapsed seconds when the last case finished
    bool line_shown_ = false;
};

// "0:07", "12:34", "1:02:03".
std::string format_clock(double seconds);

}  // namespace asb::report
