// Which cases a run takes: files and folders, tier, name filters and shard.
#include <fnmatch.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <span>
#include <tuple>

#include "cli/cli.hpp"
#include "io/bounded_read.hpp"
#include "io/digest.hpp"
#include "model/case_loader.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

std::vector<fs::path> collect_cases(const std::vector<std::string>& args, std::vector<std::string>& errors,
                                    std::vector<UnreadableFile>* unreadable) {
    std::vector<fs::path> out;
    std::vector<std::string> inputs = args;
    if (inputs.empty()) inputs.push_back(default_cases_dir().string());
    for (const auto& a : inputs) {
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            std::vector<fs::path> found;
            // A folder that cannot be walked (a symlink loop, no permission) is reported by path; the
            // other cases still load.
            auto it = fs::recursive_directory_iterator(a, fs::directory_options::none, ec);
            if (ec) errors.push_back(a + ": cannot list the folder: " + ec.message());
            for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
                std::error_code entry_error;
                if (it->is_directory(entry_error) && it->path().filename() == "scenes") {
                    it.disable_recursion_pending();
                    continue;
                }
                if (it->path().extension() != ".json" || it->path().filename() == "schema.json") continue;
                if (it->is_regular_file(entry_error)) {
                    found.push_back(it->path());
                } else if (entry_error || it->is_symlink(entry_error)) {
                    std::string problem = io::input_file_problem(it->path());
                    if (problem.empty()) problem = "not a readable regular file";
                    if (unreadable)
                        unreadable->push_back({it->path(), problem});
                    else
                        errors.push_back(it->path().string() + ": " + problem);
                }
            }
            if (ec) errors.push_back(a + ": cannot list the folder: " + ec.message());
            std::sort(found.begin(), found.end());
            if (found.empty() && !ec) errors.push_back(a + ": the folder holds no case file (*.json)");
            out.insert(out.end(), found.begin(), found.end());
        } else if (fs::exists(a, ec)) {
            out.emplace_back(a);
        } else {
            errors.push_back(a + ": no such file or folder");
        }
    }
    return out;
}

std::optional<double> parse_number(const std::string& text) {
    if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) return std::nullopt;
    return value;
}

std::optional<std::pair<uint32_t, uint32_t>> parse_shard(const std::string& text) {
    const auto slash = text.find('/');
    if (slash == std::string::npos) return std::nullopt;
    auto number = [](std::string_view digits) -> std::optional<uint32_t> {
        uint32_t value = 0;
        if (digits.empty() || digits.size() > 10) return std::nullopt;
        auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
        if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
        return value;
    };
    auto k = number(std::string_view(text).substr(0, slash));
    auto n = number(std::string_view(text).substr(slash + 1));
    if (!k || !n || *n == 0 || *k >= *n) return std::nullopt;
    return std::pair{*k, *n};
}

namespace {

// The whole selection's identity: every case's name and file, in the order shards split it.
std::string selection_digest(const LoadedCases& selected) {
    io::Digester digester;
    for (const auto& [path, c] : selected) {
        std::string text;
        if (const auto problem = io::read_input_file(path, text); !problem.empty()) text = "unreadable: " + problem;
        digester.add_bytes(std::as_bytes(std::span(c.name)));
        digester.add_bytes(std::as_bytes(std::span(text)));
    }
    return digester.finish().hex();
}

}  // namespace

Selected select_cases(const Selection& selection, std::vector<std::string>& errors, bool keep_going) {
    Selected out;
    const auto files = collect_cases(selection.cases, errors, keep_going ? &out.unreadable : nullptr);
    uint32_t shard_k = 0, shard_n = 1;
    if (!selection.shard.empty()) {
        if (auto shard = parse_shard(selection.shard))
            std::tie(shard_k, shard_n) = *shard;
        else
            errors.push_back("--shard " + selection.shard + ": expected K/N with 0 <= K < N, digits only");
    }
    // Files named on the command line run whatever their tier; folders give their cases of the tier.
    auto named = [&](const fs::path& file) {
        return std::any_of(selection.cases.begin(), selection.cases.end(), [&](const std::string& arg) {
            std::error_code ec;
            return !fs::is_directory(arg, ec) && fs::path(arg) == file;
        });
    };
    LoadedCases selected;
    size_t loaded = 0;
    for (const auto& f : files) {
        auto result = model::load_case_file(f);
        if (!result.errors.empty()) {
            // Only files the case names are at fault (a binary array missing or changed): a run
            // reports the case as an error and runs the others.
            const bool named_files_only = std::all_of(result.errors.begin(), result.errors.end(),
                                                      [](const model::Diagnostic& d) { return d.in_named_file; });
            if (keep_going && named_files_only) {
                std::string problem;
                for (const auto& d : result.errors) problem += (problem.empty() ? "" : "; ") + model::format_diagnostic(d);
                out.unreadable.push_back({f, problem});
                continue;
            }
            for (const auto& d : result.errors) errors.push_back(model::format_diagnostic(d));
            continue;
        }
        ++loaded;
        model::Case& c = *result.value;
        if (!named(f) && selection.tier != "all" && std::string(model::to_string(c.tier)) != selection.tier) continue;
        if (!selection.filters.empty() &&
            std::none_of(selection.filters.begin(), selection.filters.end(),
                         [&](const std::string& g) { return fnmatch(g.c_str(), c.name.c_str(), 0) == 0; }))
            continue;
        selected.emplace_back(f, std::move(c));
    }
    std::sort(selected.begin(), selected.end(), [](auto& x, auto& y) { return x.second.name < y.second.name; });
    for (size_t i = 1; i < selected.size(); ++i)
        if (selected[i].second.name == selected[i - 1].second.name)
            errors.push_back(selected[i].first.string() + ": case name \"" + selected[i].second.name +
                             "\" is also used by " + selected[i - 1].first.string());
    if (errors.empty() && selected.empty() && out.unreadable.empty()) {
        std::string what = std::to_string(loaded) + " case file(s) loaded, none of tier " + selection.tier;
        for (const auto& g : selection.filters) what += (&g == &selection.filters.front() ? " matching " : " or ") + g;
        errors.push_back("no case selected: " + what);
    }
    if (shard_n > 1) {  // deterministic: by position in the name-sorted list
        out.shard = result::ShardManifest{shard_k, shard_n, static_cast<uint32_t>(selected.size()),
                                          selection_digest(selected)};
        LoadedCases mine;
        for (size_t i = 0; i < selected.size(); ++i)
            if (i % shard_n == shard_k) mine.push_back(std::move(selected[i]));
        selected = std::move(mine);
    }
    out.cases = std::move(selected);
    return out;
}

std::string utc_now(const char* format) {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, format, &tm);
    return buf;
}

}  // namespace asb::cli
