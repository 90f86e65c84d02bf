#include "report/progress.hpp"

#include <algorithm>
#include <chrono>
#include <map>

#include "io/text_format.hpp"
#include "report/detail.hpp"

namespace asb::report {

namespace {

double steady_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string one_line(std::string_view text) {
    std::string out;
    for (char c : text) out += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
    return out;
}

std::string pad(const std::string& text, std::size_t width) {
    return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

}  // namespace

std::string format_clock(double seconds) {
    const auto whole = static_cast<long long>(std::max(0.0, seconds) + 0.5);
    const long long hours = whole / 3600, minutes = (whole / 60) % 60, secs = whole % 60;
    char buffer[32];
    if (hours > 0) {
        std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", hours, minutes, secs);
    } else {
        std::snprintf(buffer, sizeof buffer, "%lld:%02lld", minutes, secs);
    }
    return buffer;
}

ProgressReporter::ProgressReporter(std::FILE* out, bool is_terminal, Verbosity verbosity, Clock clock)
    : out_(out),
      is_terminal_(is_terminal),
      verbosity_(verbosity),
      clock_(clock ? std::move(clock) : steady_seconds) {
    start_ = clock_();
}

double ProgressReporter::elapsed() const {
    return clock_() - start_;
}

void ProgressReporter::write(const std::string& text) {
    std::fwrite(text.data(), 1, text.size(), out_);
    std::fflush(out_);
}

void ProgressReporter::clear_line() {
    if (line_shown_) write("\r\033[K");
    line_shown_ = false;
}

void ProgressReporter::draw_line() {
    if (!is_terminal_ || verbosity_ == Verbosity::quiet) return;
    const double now = elapsed();
    std::string line = "\r\033[K[" + std::to_string(finished_) + "/" + std::to_string(total_) + "] " +
                       format_clock(now) + " elapsed, ";
    if (finished_ > 0) {
        const double mean = last_finish_ / static_cast<double>(finished_);
        const std::size_t remaining = total_ > finished_ ? total_ - finished_ : 0;
        line += std::string("~") + format_clock(mean * static_cast<double>(remaining)) + " left";
    } else {
        line += "time left unknown";
    }
    if (!current_.empty()) line += " | " + one_line(current_);
    write(line);
    line_shown_ = true;
}

void ProgressReporter::refresh() {
    draw_line();
}

void ProgressReporter::case_started(const std::string& name, std::size_t index, std::size_t total) {
    current_ = name;
    total_ = total;
    if (is_terminal_) {
        draw_line();
    } else if (verbosity_ == Verbosity::verbose) {
        write(std::string("[") + std::to_string(index + 1) + "/" + std::to_string(total) + "] start " +
              one_line(name) + "\n");
    }
}

void ProgressReporter::case_finished(const result::CaseResult& case_result) {
    ++finished_;
    last_finish_ = elapsed();
    total_ = std::max(total_, finished_);
    if (current_ == case_result.name) current_.clear();
    const bool bad = detail::verdict_is_bad(case_result.verdict);
    const bool warned = !detail::warnings_text(case_result).empty();
    const bool show = verbosity_ == Verbosity::verbose || bad || warned ||
                      (!is_terminal_ && verbosity_ == Verbosity::normal);
    if (show) {
        std::string line = std::string("[") + std::to_string(finished_) + "/" + std::to_string(total_) + "] " +
                           std::string(result::to_string(case_result.verdict)) + " " + one_line(case_result.name) + " (" +
                           detail::format_double("%.2f", case_result.wall_seconds) + " s)";
        const std::string detail_text = detail::verdict_with_detail(case_result);
        const std::string plain(result::to_string(case_result.verdict));
        if (detail_text != plain) line.append(" ").append(one_line(detail_text.substr(plain.size() + 1)));  // "(...)"
        if (!case_result.reason.empty() && case_result.verdict != result::Verdict::passed &&
            case_result.verdict != result::Verdict::warned) {
            line += ": " + one_line(case_result.reason);
        }
        line += "\n";
        if (verbosity_ == Verbosity::verbose) {
            for (const auto& mismatch : detail::first_mismatch_lines(case_result, 5, false)) {
                line += "    " + one_line(mismatch) + "\n";
            }
        }
        clear_line();
        write(line);
    }
    draw_line();
}

void ProgressReporter::finish(const result::RunResult& run, const std::filesystem::path& report_location) {
    clear_line();
    std::string out;
    if (verbosity_ != Verbosity::quiet && !run.cases.empty()) {
        const std::vector<std::string> header = {"Case",    "Verdict",   "Build tri/s", "Trace rays/s", "B/prim",
                                                 "AS size", "Compaction", "Timing err", "Mismatches", "Warnings"};
        std::vector<std::vector<std::string>> rows;
        for (const auto& case_result : run.cases) {
            const auto metrics = detail::key_metrics(case_result);
            auto range = [](const std::optional<detail::ValueRange>& value, std::string (*format)(double)) {
                return value ? detail::format_range(*value, format) : std::string("-");
            };
            std::string timing = metrics.timing_error ? detail::format_percent(*metrics.timing_error) : "-";
            if (metrics.timing_error && !metrics.timing_targets_reached) timing += " (missed)";
            const std::string warnings = detail::warnings_text(case_result);
            rows.push_back({one_line(case_result.name), std::string(result::to_string(case_result.verdict)),
                            range(metrics.build_rate, detail::format_si), range(metrics.trace_rate, detail::format_si),
                            range(detail::bytes_per_primitive(case_result), detail::format_si),
                            metrics.structure_bytes ? io::format_bytes(*metrics.structure_bytes) : "-",
                            range(metrics.compaction_ratio, detail::format_ratio), timing,
                            std::to_string(metrics.mismatches), warnings.empty() ? "-" : one_line(warnings)});
        }
        std::vector<std::size_t> widths(header.size());
        for (std::size_t c = 0; c < header.size(); ++c) {
            widths[c] = header[c].size();
            for (const auto& row : rows) widths[c] = std::max(widths[c], row[c].size());
        }
        auto format_row = [&widths](const std::vector<std::string>& row) {
            std::string line;
            for (std::size_t c = 0; c < row.size(); ++c) {
                line += c + 1 < row.size() ? pad(row[c], widths[c]) + "  " : row[c];
            }
            return line + "\n";
        };
        out += format_row(header);
        for (const auto& row : rows) out += format_row(row);
    }
    const std::string counts = detail::verdict_counts(run.cases);
    out += std::to_string(run.cases.size()) + " case(s)" + (counts.empty() ? "" : ": " + counts) + " in " +
           format_clock(elapsed()) + "\n";
    for (const auto& case_result : run.cases)
        for (const auto& line : detail::change_lines(case_result, true))
            out += "REGRESSION " + one_line(case_result.name) + ": " + one_line(line) + "\n";
    if (!run.complete)
        out += "INCOMPLETE run: interrupted after " + std::to_string(run.cases.size()) + " case(s)\n";
    if (!report_location.empty()) out += "Report: " + report_location.string() + "\n";
    write(out);
}

}  // namespace asb::report
