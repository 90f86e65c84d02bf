#include "runner/reference_cache.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "io/atomic_file.hpp"
#include "io/text_format.hpp"

namespace asb::runner {

reference::ExpectedBatch ReferenceCache::get(const reference::SceneState& state, const scene::RayBatch& batch,
                                             const reference::TraceOptions& options) {
    uint64_t key = reference::content_key(state, batch, options);
    auto path = dir_.empty() ? std::filesystem::path() : dir_ / (io::hex_digits(key, 16) + ".bin");
    if (!path.empty()) {
        std::ifstream in(path, std::ios::binary);
        if (in) {
            std::vector<char> data((std::istreambuf_iterator<char>(in)), {});
            try {
                auto expected = reference::from_bytes(std::as_bytes(std::span(data)));
                if (expected.content_key == key) {
                    ++ledger_.reference_cache_hits;
                    return expected;
                }
            } catch (const std::exception&) {  // stale or damaged: recompute and replace
            }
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
    last_compute_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - compute_start).count();
    ++ledger_.reference_computed;
    ledger_.reference_seconds += last_compute_seconds_;
    if (!path.empty()) {
        auto bytes = reference::to_bytes(expected);
        std::string content(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        try {
            io::write_file_atomically(path, content, io::Durability::cache);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "asbench: warning: reference cache not written: %s\n", e.what());
        }
    }
    return expected;
}

}  // namespace asb::runner
