// asbench_testing's hooks, read from the environment: the worker of the case named in
// ASBENCH_TEST_CRASH_CASE raises SIGSEGV, of ASBENCH_TEST_HANG_CASE sleeps forever, of
// ASBENCH_TEST_OOM_CASE allocates under a lowered address-space limit until std::bad_alloc;
// ASBENCH_TEST_CORRUPT_INSTANCE=1 shifts instance 0 by +1 in x on the device side only;
// ASBENCH_TEST_CORRUPT_RECORD=1 makes ray 0 of every batch wrong in what the device recorded: a
// hit's t grows by 0.125, a miss (or an unwritten record) becomes a closest hit at t = 1;
// ASBENCH_TEST_CORRUPT_POSITIONS=1 moves one coordinate (y of V1) of the first fetched committed
// position of every batch by one ulp.
// ASBENCH_TEST_CORRUPT_RAY_ARGUMENT=FIELD:N (FIELD miss_index, cull_mask or sbt_offset) flips the
// lowest bit of that argument of ray N of every batch with per-ray arguments, on the device side only.
#include <cmath>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include "isolation/test_hooks.hpp"

namespace asb::isolation {
namespace {

std::string environment(const char* name) {
    const char* v = std::getenv(name);
    return v ? v : "";
}

// Allocate under an address-space limit 256 MiB above what is mapped now, until the allocator
// fails. The limit is restored on the way out.
void exhaust_memory() {
    rlimit old{};
    ::getrlimit(RLIMIT_AS, &old);
    struct Restore {
        rlimit limit;
        ~Restore() { ::setrlimit(RLIMIT_AS, &limit); }
    } restore{old};
    uint64_t mapped_kib = 0;
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "VmSize:") {
            status >> mapped_kib;
            break;
        }
        status.ignore(4096, '\n');
    }
    rlimit lowered = old;
    lowered.rlim_cur = static_cast<rlim_t>((mapped_kib + 256 * 1024) * 1024);
    if (old.rlim_cur != RLIM_INFINITY && old.rlim_cur < lowered.rlim_cur) lowered.rlim_cur = old.rlim_cur;
    if (::setrlimit(RLIMIT_AS, &lowered) != 0)
        throw std::runtime_error(std::string("test hook: cannot lower RLIMIT_AS: ") + std::strerror(errno));
    std::vector<std::unique_ptr<char[]>> chunks;
    for (int i = 0; i < 4096; ++i) {  // 64 GiB of address space at most
        // nothrow + throw: the same as operator new, and also under ASan's allocator_may_return_null.
        char* chunk = new (std::nothrow) char[16u << 20];
        if (!chunk) throw std::bad_alloc();
        chunks.emplace_back(chunk);
    }
    throw std::runtime_error("test hook: the address-space limit did not stop the allocations");
}

// ASBENCH_TEST_CORRUPT_RAY_ARGUMENT's FIELD:N: ray N of a per-ray batch gets a set of its own,
// a copy of its set with the field's lowest bit flipped.
std::function<void(scene::RayBatch&)> corrupt_ray_argument(const std::string& spec) {
    const auto colon = spec.find(':');
    const std::string field = spec.substr(0, colon);
    uint32_t scene::RayArguments::*member = nullptr;
    if (field == "miss_index") member = &scene::RayArguments::miss_index;
    if (field == "cull_mask") member = &scene::RayArguments::cull_mask;
    if (field == "sbt_offset") member = &scene::RayArguments::sbt_offset;
    if (member == nullptr || colon == std::string::npos)
        throw std::runtime_error("test hook: ASBENCH_TEST_CORRUPT_RAY_ARGUMENT is FIELD:RAY, FIELD one of "
                                 "miss_index, cull_mask, sbt_offset; found " + spec);
    const auto ray = static_cast<size_t>(std::stoul(spec.substr(colon + 1)));
    return [member, ray](scene::RayBatch& batch) {
        if (!batch.per_ray() || ray >= batch.rays.size()) return;
        scene::RayArguments a = batch.arguments(ray);
        a.*member ^= 1u;
        batch.argument_of_ray[ray] = static_cast<uint32_t>(batch.argument_sets.size());
        batch.argument_sets.push_back(a);
    };
}

}  // namespace

TestHooks test_hooks() {
    TestHooks hooks;
    const std::string crash = environment("ASBENCH_TEST_CRASH_CASE"), hang = environment("ASBENCH_TEST_HANG_CASE"),
                      oom = environment("ASBENCH_TEST_OOM_CASE");
    if (!crash.empty() || !hang.empty() || !oom.empty())
        hooks.before_case = [crash, hang, oom](const model::Case& c) {
            if (c.name == crash) {
                std::signal(SIGSEGV, SIG_DFL);  // a plain crash, also under ASan (which catches SIGSEGV)
                std::raise(SIGSEGV);
            }
            if (c.name == hang)
                for (;;) ::pause();
            if (c.name == oom) exhaust_memory();
        };
    if (environment("ASBENCH_TEST_CORRUPT_RECORD") == "1")
        hooks.tamper_device_records = [](probes::BatchRecords& records) {
            if (records.hits.empty()) return;
            probes::HitRecord& h = records.hits[0];
            if (h.outcome == probes::outcome_closest_hit) {
                h.t += 0.125f;
                return;
            }
            h.outcome = probes::outcome_closest_hit;
            h.closest_hit_invocations = 1;
            h.miss_invocations = 0;
            h.t = 1.0f;
        };
    if (environment("ASBENCH_TEST_CORRUPT_POSITIONS") == "1")
        hooks.tamper_device_records = [](probes::BatchRecords& records) {
            for (auto& p : records.positions) {
                auto& s = p.slot[probes::position_slot_committed];
                if (s.count == 0) continue;
                s.vertices[4] = std::nextafter(s.vertices[4], INFINITY);
                return;
            }
        };
    if (const std::string spec = environment("ASBENCH_TEST_CORRUPT_RAY_ARGUMENT"); !spec.empty())
        hooks.tamper_device_arguments = corrupt_ray_argument(spec);
    if (environment("ASBENCH_TEST_CORRUPT_INSTANCE") == "1")
        hooks.tamper_device_instances = [](std::vector<scene::Instance>& instances) {
            if (!instances.empty()) instances[0].transform[3] += 1.0f;
        };
    return hooks;
}

}  // namespace asb::isolation
