// The report folder reports/<run_id>/ and the reports/latest link.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "io/atomic_file.hpp"
#include "report/report.hpp"

namespace asb::report {

namespace {

void check_run_id(const std::string& run_id) {
    const bool unusable = run_id.empty() || run_id == "." || run_id == ".." || run_id == "latest" ||
                          run_id == "latest.tmp" || run_id.find('/') != std::string::npos ||
                          run_id.find('\0') != std::string::npos;
    if (unusable) {
        throw std::runtime_error("run id \"" + run_id + "\" cannot name a report folder");
    }
}

// Points reports_dir/latest at `target` (relative): a fresh symlink latest.tmp renamed over latest.
void point_latest_at(const std::filesystem::path& reports_dir, const std::string& target) {
    const auto latest = reports_dir / "latest";
    const auto temporary = reports_dir / "latest.tmp";
    std::error_code error;
    std::filesystem::remove(temporary, error);  // a stale one from an interrupted writer
    std::filesystem::create_symlink(target, temporary, error);
    if (error) {
        throw std::runtime_error("cannot create the link " + temporary.string() + ": " + error.message());
    }
    if (std::rename(temporary.c_str(), latest.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        std::filesystem::remove(temporary, error);
        throw std::runtime_error("cannot point " + latest.string() + " at " + target + ": " + reason +
                                 " (is latest a folder rather than a link?)");
    }
}

}  // namespace

std::filesystem::path write_report_folder(const std::filesystem::path& reports_dir,
                                          const result::RunResult& run,
                                          const std::vector<BaselineChangeLine>* changes,
                                          const ReportFolderOptions& options) {
    check_run_id(run.run_id);
    const auto folder = reports_dir / run.run_id;
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error)
        throw std::runtime_error("cannot create the report folder " + folder.string() + ": " +
                                 error.message());
    io::write_file_atomically(folder / "results.json", results_to_json(run));
    io::write_file_atomically(folder / "summary.md", summary_markdown(run, changes));
    io::write_file_atomically(folder / "junit.xml", junit_xml(run));
    io::write_file_atomically(folder / "report.html", report_html({run}, changes, options.html));
    point_latest_at(reports_dir, run.run_id);
    return folder;
}

}  // namespace asb::report
