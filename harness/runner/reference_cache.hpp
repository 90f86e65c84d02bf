// The reference result of one trace, from the disk cache when the same inputs were traced before,
// else computed (and the reference scene's BVHs rebuilt when the traced state changed). Entries are
// checked files (io/checked_file.hpp) named by the XXH3-128 key of every input of the trace: one
// that is damaged, edited, misplaced or not a file is reported by path, recomputed and replaced.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "reference/reference.hpp"
#include "result/run_result.hpp"

namespace asb::runner {

// The format name of the entries (it carries the reference's format version).
std::string reference_cache_format();

class ReferenceCache {
  public:
    // `dir` empty: no disk cache.
    ReferenceCache(std::filesystem::path dir, result::WorkLedger& ledger) : dir_(std::move(dir)), ledger_(ledger) {}

    reference::ExpectedBatch get(const reference::SceneState& state, const scene::RayBatch& batch,
                                 const reference::TraceOptions& options);

    // Seconds the last computed result took (BVH build and trace; not the cache file I/O).
    double last_compute_seconds() const { return last_compute_seconds_; }

  private:
    double last_compute_seconds_ = 0;
    std::filesystem::path dir_;
    result::WorkLedger& ledger_;
    std::unique_ptr<reference::ReferenceScene> scene_;
    std::vector<const scene::BlasState*> scene_blas_states_;
    const std::vector<scene::Instance>* scene_instances_ = nullptr;
};

}  // namespace asb::runner
