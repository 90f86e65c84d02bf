#include <gtest/gtest.h>

#include "probes/record.hpp"
#include "runner/memory_estimate.hpp"
#include "scene_test_support.hpp"

namespace asb::runner {
namespace {

using scene::testing::call;
using scene::testing::single_blas_case;
using scene::testing::triangle_geometry;

constexpr uint64_t gib = uint64_t{1} << 30;

model::Case grid(uint64_t n) {
    auto c = single_blas_case({triangle_geometry("g", call("grid", {{"nx", double(n)}, {"ny", double(n)}}))});
    model::RayBatch batch;
    batch.name = "rays";
    batch.rays = call("ortho_grid", {{"width", 256}, {"height", 256}});
    c.ray_batches = {batch};
    return c;
}

TEST(MemoryEstimate, GrowsWithTheWorkAndWithWhatIsRecorded) {
    const auto small = estimate_memory(grid(64), "."), large = estimate_memory(grid(1024), ".");
    EXPECT_GT(large.device_bytes, small.device_bytes);
    EXPECT_GT(large.host_bytes, small.host_bytes);
    // Every structure must fit: at least the measured bytes per triangle of both drivers.
    EXPECT_GE(large.device_bytes, large.counts.triangles * 104);

    auto compacted = grid(1024);
    compacted.blases[0].compact = true;
    EXPECT_GT(estimate_memory(compacted, ".").device_bytes, large.device_bytes);
    auto builtins = grid(1024);
    builtins.check.probes.push_back(model::ProbeSet::builtins);
    EXPECT_GE(estimate_memory(builtins, ".").device_bytes - large.device_bytes,
              large.counts.rays * sizeof(probes::BuiltinsRecord));
}

TEST(MemoryEstimate, TheLargestGridIsRefusedOnA24GiBMachineAndNamesItsCounts) {
    const auto e = estimate_memory(grid(16384), ".");
    const auto refusal = memory_refusal(e, {20 * gib, 22 * gib, true, 0});
    ASSERT_TRUE(refusal);
    EXPECT_NE(refusal->find("536870912 triangles"), std::string::npos) << *refusal;
    EXPECT_NE(refusal->find("available (the device is the CPU)"), std::string::npos) << *refusal;
    // A GPU with a 141 GiB heap: the device side fits, nothing is refused for it.
    EXPECT_FALSE(memory_refusal(e, {141 * gib, 0, false, 0}));
}

TEST(MemoryEstimate, EachLimitRefusesOnItsOwn) {
    MemoryEstimate e;
    e.device_bytes = 3 * gib;
    e.host_bytes = 1 * gib;
    EXPECT_FALSE(memory_refusal(e, {}));  // nothing known: nothing refused
    EXPECT_FALSE(memory_refusal(e, {4 * gib, 2 * gib, false, 0}));
    auto heap = memory_refusal(e, {2 * gib, 0, false, 0});
    ASSERT_TRUE(heap);
    EXPECT_NE(heap->find("largest device-local heap"), std::string::npos) << *heap;
    auto host = memory_refusal(e, {0, gib / 2, false, 0});
    ASSERT_TRUE(host);
    EXPECT_NE(host->find("of host memory"), std::string::npos) << *host;
    // A CPU device: device and host come out of the same memory.
    EXPECT_TRUE(memory_refusal(e, {8 * gib, 3 * gib, true, 0}));
    EXPECT_FALSE(memory_refusal(e, {8 * gib, 5 * gib, true, 0}));
    auto limit = memory_refusal(e, {8 * gib, 8 * gib, false, 3 * gib});
    ASSERT_TRUE(limit);
    EXPECT_NE(limit->find("the limit of 3 GiB"), std::string::npos) << *limit;
}

TEST(MemoryEstimate, HostAvailableIsRead) {
    EXPECT_GT(host_available_bytes(), 0u);  // Linux: /proc/meminfo has MemAvailable
}

}  // namespace
}  // namespace asb::runner
