// The acceleration-structure builder: every operation on a structure (build, update, batched
// builds, property queries, compaction and clone copies, serialization) as one call that records,
// submits and waits, and as a RepeatedCommand that the runner times. The runner asks for
// operations; it records no commands. Knows the scene's bytes through BuildInputs, nothing of JSON.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "vulkan/acceleration.hpp"
#include "vulkan/repeated.hpp"

namespace asb::vk {

// A structure made by a copy, and the device time of the copy.
struct CopiedStructure {
    AccelerationStructure structure;
    double device_seconds = 0;
};

// What a serialization round trip found; the header checks are reported, not thrown.
struct SerializationResult {
    AccelerationStructure deserialized;  // empty when the driver calls the data incompatible
    VkDeviceSize serialized_size = 0;
    bool header_driver_uuid_matches = false;
    uint8_t header_driver_uuid[VK_UUID_SIZE]{};  // as found in the serialized header
    bool header_size_matches = false;
    bool compatible = false;
    double serialize_seconds = 0;
    double deserialize_seconds = 0;
};

// The serialized header (Vulkan spec, vkCmdCopyAccelerationStructureToMemoryKHR): driverUUID, the
// compatibility UUID, the serialized size, the deserialized size and the bottom-level handles
// (which a top-level structure lists: their count and order are the implementation's).
struct SerializedHeader {
    uint8_t driver_uuid[VK_UUID_SIZE]{};
    uint64_t serialized_size = 0;
    uint64_t deserialized_size = 0;
    std::vector<uint64_t> blas_handles;
};

// A serialized structure in device memory, at the 256-byte alignment the copies need
// (VUID-vkCmdCopyAccelerationStructureToMemoryKHR-pInfo-03740).
struct SerializedMemory {
    Buffer buffer;
    VkDeviceAddress address = 0;  // aligned, inside buffer
    VkDeviceSize offset = 0;      // of address in buffer
    VkDeviceSize size = 0;
};

// A structure serialized into device memory, with its header read back.
struct SerializedStructure {
    SerializedMemory memory;
    SerializedHeader header;
    bool compatible = false;  // vkGetDeviceAccelerationStructureCompatibilityKHR on the header
    double serialize_seconds = 0;
};

// Times one operation of a sequence (compaction, the serialization round trip) and returns its
// device seconds; `operation` names it ("compact", "serialize", "deserialize"). Empty: run once.
using OperationTimer = std::function<double(const char* operation, const RepeatedCommand& command)>;

class AsBuilder {
  public:
    AsBuilder(Device& device, Commands& commands, Scratch& scratch)
        : device_(device), commands_(commands), scratch_(scratch) {}

    // A build (mode BUILD) or update (mode UPDATE, from `src`) of `inputs` into `dst`, after a
    // barrier that orders it behind earlier structure writes; scratch from the shared pool.
    RepeatedCommand build_command(const BuildInputs& inputs, VkBuildAccelerationStructureModeKHR mode,
                                  const AccelerationStructure* src, AccelerationStructure& dst);
    double build(const BuildInputs& inputs, VkBuildAccelerationStructureModeKHR mode,
                 const AccelerationStructure* src, AccelerationStructure& dst);

    // A build recorded, then `write` run on the host (writing the inputs' mapped memory), then
    // submitted and waited: the inputs are read at execution, not at recording. Not timed.
    void build_then_write(const BuildInputs& inputs, AccelerationStructure& dst, const std::function<void()>& write);

    // Several BLAS builds recorded together: in one vkCmdBuildAccelerationStructuresKHR call
    // (`one_call`) or one call each; each build has its own scratch region, so neither needs a
    // barrier between the builds.
    RepeatedCommand batched_build_command(const std::vector<const BuildInputs*>& inputs,
                                          const std::vector<AccelerationStructure*>& dsts, bool one_call);

    // A property query (compacted size, serialization size) of one structure, read back.
    VkDeviceSize query(const AccelerationStructure& structure, VkQueryType type);

    // A copy of `src` into `dst` (mode CLONE or COMPACT), after the build barrier.
    RepeatedCommand copy_command(const AccelerationStructure& src, AccelerationStructure& dst,
                                 VkCopyAccelerationStructureModeKHR mode);
    // Clones `src` into a new structure of its size (VK_COPY_ACCELERATION_STRUCTURE_MODE_CLONE_KHR).
    CopiedStructure clone(const AccelerationStructure& src, const OperationTimer& timer = {});
    // Compacts `src` into a new structure of exactly `compacted_size` bytes.
    CopiedStructure compact(const AccelerationStructure& src, VkDeviceSize compacted_size,
                            const OperationTimer& timer = {});

    // Serialization: the memory for `src`'s serialized form (its size queried), the copy into it,
    // and the copy back into a structure.
    SerializedMemory serialization_memory(const AccelerationStructure& src);
    RepeatedCommand serialize_command(const AccelerationStructure& src, const SerializedMemory& memory);
    RepeatedCommand deserialize_command(const SerializedMemory& memory, AccelerationStructure& dst);
    // The serialization copy once (timed as "serialize"), the header read back and checked for
    // compatibility.
    SerializedStructure serialize(const AccelerationStructure& src, const OperationTimer& timer = {});
    // Rewrites the header's bottom-level handles through `patch` (old address -> new) in device
    // memory, as deserializing a top-level structure over new BLASes requires; false when a
    // non-zero handle has no entry (a zero one, an inactive instance's null reference, stays zero).
    bool patch_blas_handles(SerializedStructure& serialized, const std::vector<std::pair<uint64_t, uint64_t>>& patch);
    // The copy back into a new structure of `type` (timed as "deserialize").
    CopiedStructure deserialize(const SerializedStructure& serialized, VkAccelerationStructureTypeKHR type,
                                const OperationTimer& timer = {});
    // The round trip once, with the header checks of R7.6.
    SerializationResult serialize_round_trip(const AccelerationStructure& src, const OperationTimer& timer = {});

    // One repetition of `command`, submitted and waited: its device seconds.
    double run_once(const RepeatedCommand& command);
    // `repetitions` repetitions in one submission (RepeatedCommand's contract).
    RepetitionTimes run(const RepeatedCommand& command, uint32_t repetitions);
    double plain_loop(const RepeatedCommand& command, uint32_t repetitions);
    double timed(const OperationTimer& timer, const char* operation, const RepeatedCommand& command);

    Device& device() { return device_; }
    Commands& commands() { return commands_; }

  private:
    Device& device_;
    Commands& commands_;
    Scratch& scratch_;
};

}  // namespace asb::vk
