// The report folder reports/<run_id>/ and the reports/latest link.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <signal.h>
#include <unistd.h>

#include <cstdlib>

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

}  // namespace

// Removes the link temporaries that interrupted writers left: "latest.tmp-<pid>" of processes that
// are gone (a live one may be another run pointing latest right now).
void remove_stale_temporaries(const std::filesystem::path& reports_dir) {
    std::error_code error;
    for (auto it = std::filesystem::directory_iterator(reports_dir, error); !error && it != std::filesystem::directory_iterator();
         it.increment(error)) {
        const std::string name = it->path().filename().string();
        if (name.rfind("latest.tmp", 0) != 0) continue;
        const std::string pid_text = name.size() > 11 ? name.substr(11) : "";
        char* end = nullptr;
        const long pid = pid_text.empty() ? 0 : std::strtol(pid_text.c_str(), &end, 10);
        const bool alive = pid > 0 && end && *end == '\0' && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
        std::error_code ignored;
        if (!alive) std::filesystem::remove(it->path(), ignored);
    }
}

void point_latest_at(const std::filesystem::path& reports_dir, const std::string& target) {
    const auto latest = reports_dir / "latest";
    remove_stale_temporaries(reports_dir);
    // Unique per process, so that two runs pointing latest at once do not share the temporary.
    const auto temporary = reports_dir / ("latest.tmp-" + std::to_string(::getpid()));
    std::error_code error;
    std::filesystem::remove(temporary, error);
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

void write_report_files(const std::filesystem::path& folder, const result::RunResult& run,
                        const ReportFolderOptions& options) {
    io::write_file_atomically(folder / "summary.md", summary_markdown(run));
    io::write_file_atomically(folder / "junit.xml", junit_xml(run));
    io::write_file_atomically(folder / "report.html", report_html({run}, options.html));
    // results.json last: a reader that finds it complete finds the other files written.
    io::write_file_atomically(folder / "results.json", results_to_json(run));
}

std::filesystem::path write_report_folder(const std::filesystem::path& reports_dir,
                                          const result::RunResult& run, const ReportFolderOptions& options) {
    check_run_id(run.run_id);
    const auto folder = reports_dir / run.run_id;
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error)
        throw std::runtime_error("cannot create the report folder " + folder.string() + ": " +
                                 error.message());
    write_report_files(folder, run, options);
    point_latest_at(reports_dir, run.run_id);
    return folder;
}

}  // namespace asb::report
