#include "report/run_folder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/bounded_read.hpp"

namespace asb::report {
namespace fs = std::filesystem;

namespace {

std::string read_whole(const fs::path& path) {
    std::string text;
    if (const auto problem = io::read_input_file(path, text); !problem.empty())
        throw std::runtime_error(path.string() + ": cannot read: " + problem);
    return text;
}

// One line of the journal: the case as a one-case run, on one line.
std::string journal_line(const result::CaseResult& case_result) {
    result::RunResult one;
    one.cases.push_back(case_result);
    std::string text = results_to_json(one);
    std::string line;
    line.reserve(text.size());
    for (char c : text)
        if (c != '\n') line += c;  // results_to_json escapes newlines inside strings
    return line + "\n";
}

}  // namespace

RunFolder RunFolder::open(const fs::path& reports_dir, result::RunResult& run) {
    std::error_code error;
    fs::create_directories(reports_dir, error);
    if (error) throw std::runtime_error("cannot create the reports folder " + reports_dir.string() + ": " + error.message());
    const std::string wanted = run.run_id;
    for (int attempt = 1; attempt < 1000; ++attempt) {
        run.run_id = attempt == 1 ? wanted : wanted + "-" + std::to_string(attempt);
        if (run.run_id == "latest" || run.run_id.find('/') != std::string::npos)
            throw std::runtime_error("run id \"" + run.run_id + "\" cannot name a report folder");
        const fs::path folder = reports_dir / run.run_id;
        if (::mkdir(folder.c_str(), 0755) == 0) {
            RunFolder opened(reports_dir, folder);
            result::RunResult started = run;
            started.complete = false;
            started.cases.clear();
            io::write_file_atomically(folder / "results.json", results_to_json(started));
            point_latest_at(reports_dir, run.run_id);
            return opened;
        }
        if (errno != EEXIST)
            throw std::runtime_error("cannot create the report folder " + folder.string() + ": " + std::strerror(errno));
    }
    throw std::runtime_error("no free report folder name for run " + wanted + " in " + reports_dir.string());
}

void RunFolder::append(const result::CaseResult& case_result) {
    const std::string line = journal_line(case_result);
    const fs::path path = folder_ / journal_file_name;
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot open the journal " + path.string() + ": " + std::strerror(errno));
    // One write: with O_APPEND a line is never interleaved; a kill can only cut the last one short.
    size_t written = 0;
    while (written < line.size()) {
        const ssize_t n = ::write(fd, line.data() + written, line.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const std::string reason = std::strerror(errno);
            ::close(fd);
            throw std::runtime_error("cannot append to the journal " + path.string() + ": " + reason);
        }
        written += static_cast<size_t>(n);
    }
    ::fdatasync(fd);
    ::close(fd);
}

fs::path RunFolder::finish(const result::RunResult& run, const ReportFolderOptions& options) {
    write_report_files(folder_, run, options);
    return folder_;
}

result::RunResult read_run(const fs::path& folder_or_file, size_t* dropped_lines) {
    std::error_code error;
    const bool folder = fs::is_directory(folder_or_file, error);
    const fs::path results = folder ? folder_or_file / "results.json" : folder_or_file;
    result::RunResult run = results_from_json(read_whole(results), results.string());
    const fs::path journal = results.parent_path() / journal_file_name;
    if (dropped_lines) *dropped_lines = 0;
    if (!fs::exists(journal, error)) return run;
    std::set<std::string> have;
    for (const auto& c : run.cases) have.insert(c.name);
    std::ifstream in(journal, std::ios::binary);
    std::string line;
    size_t number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty()) continue;
        result::RunResult one;
        try {
            one = results_from_json(line, journal.string() + " line " + std::to_string(number));
        } catch (const std::exception&) {
            if (dropped_lines) ++*dropped_lines;  // a line the kill cut short
            continue;
        }
        for (auto& c : one.cases)
            if (have.insert(c.name).second) run.cases.push_back(std::move(c));
    }
    return run;
}

}  // namespace asb::report
