// asbench cache verify|clear: the caches a run keeps (reference results, pipeline caches), checked
// entry by entry or removed.
#include <cstdio>

#include "cli/cmd_run.hpp"
#include "io/checked_file.hpp"
#include "runner/reference_cache.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

struct Entry {
    fs::path path;
    std::string format;
};

std::vector<Entry> entries(const fs::path& cache) {
    std::vector<Entry> out;
    std::error_code error;
    for (auto it = fs::directory_iterator(cache / "reference", error); !error && it != fs::directory_iterator();
         it.increment(error))
        out.push_back({it->path(), runner::reference_cache_format()});
    for (auto it = fs::directory_iterator(cache, error); !error && it != fs::directory_iterator(); it.increment(error))
        if (it->path().filename().string().rfind("pipelines-", 0) == 0) out.push_back({it->path(), ""});
    return out;
}

}  // namespace

int cmd_cache(const std::string& action, const std::string& cache_option) {
    const fs::path cache = cache_dir(cache_option);
    const auto found = entries(cache);
    if (action == "clear") {
        size_t removed = 0;
        for (const auto& e : found) {
            std::error_code error;
            removed += fs::remove_all(e.path, error) > 0;
            if (error) std::fprintf(stderr, "asbench: cannot remove %s: %s\n", e.path.c_str(), error.message().c_str());
        }
        std::printf("removed %zu cache entr%s from %s\n", removed, removed == 1 ? "y" : "ies", cache.c_str());
        return exit_ok;
    }
    size_t bad = 0;
    for (const auto& e : found) {
        // Pipeline caches are keyed by their file name; their format is checked as the run does.
        const std::string problem =
            e.format.empty() ? io::check_file(e.path, "asbench-pipeline-cache-v1") : io::check_file(e.path, e.format);
        const bool keyed_by_name = e.format.empty() && problem.find("named for another key") != std::string::npos;
        if (!problem.empty() && !keyed_by_name) {
            ++bad;
            std::printf("bad: %s\n", problem.c_str());
        }
    }
    std::printf("%zu cache entr%s in %s, %zu bad%s\n", found.size(), found.size() == 1 ? "y" : "ies", cache.c_str(), bad,
                bad ? " (a run recomputes and replaces them; asbench cache clear removes every entry)" : "");
    return bad ? exit_failed : exit_ok;
}

}  // namespace asb::cli
