#include "runner/reference_cache.hpp"

#include <chrono>
#include <cstdio>

#include "io/checked_file.hpp"

namespace asb::runner {

std::string reference_cache_format() {
    return "asbench-reference-v" + std::to_string(reference::ExpectedBatch::format_version);
}

reference::ExpectedBatch ReferenceCache::get(const reference::SceneState& state, const scene::RayBatch& batch,
                                             const reference::TraceOptions& options) {
    const io::Digest key = reference::content_key(state, batch, options);
    const auto path = dir_.empty() ? std::filesystem::path() : dir_ / (key.hex() + ".bin");
    if (!path.empty()) {
        io::CheckedRead read = io::read_checked_file(path, reference_cache_format(), key);
        if (read.payload) {
            try {
                auto expected = reference::from_bytes(std::as_bytes(std::span(read.payload->data(), read.payload->size())));
                if (expected.content_key == key) {
                    ++ledger_.reference_cache_hits;
                    return expected;
                }
                read.problem = path.string() + ": the entry's own key differs from its file's";
            } catch (const std::exception& e) {
                read.problem = path.string() + ": " + e.what();
            }
        }
        // A damaged, edited or misplaced entry is never used: said, recomputed and replaced.
        if (!read.problem.empty()) {
            std::fprintf(stderr, "asbench: reference cache entry rejected, recomputed: %s\n", read.problem.c_str());
            ledger_.cache_problems.push_back(read.problem);
            std::error_code ignored;
            std::filesystem::remove_all(path, ignored);  // a folder in its place goes too
        }
    }
    const auto compute_start = std::chrono::steady_clock::now();
    // The BVHs are rebuilt whenever the traced state changes (a BLAS update, a TLAS frame).
    if (!scene_ || state.blas_states != scene_blas_states_ || state.instances != scene_instances_) {
        scene_ = std::make_unique<reference::ReferenceScene>(state);
        scene_blas_states_ = state.blas_states;
        scene_instances_ = state.instances;
    }
    auto expected = scene_->trace(batch, options);
    expected.content_key = key;  // what the cached file is looked up by
    last_compute_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - compute_start).count();
    ++ledger_.reference_computed;
    ledger_.reference_seconds += last_compute_seconds_;
    if (!path.empty()) {
        const auto bytes = reference::to_bytes(expected);
        try {
            io::write_checked_file(path, reference_cache_format(),
                                   key, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench: warning: reference cache not written: %s\n", e.what());
        }
    }
    return expected;
}

}  // namespace asb::runner
