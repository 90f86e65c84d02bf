#include "vulkan/as_builder.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace asb::vk {
namespace {

// The serialized header (Vulkan spec, "Acceleration Structure Serialization"): driverUUID,
// compatibility UUID, the serialized size, the deserialized size, the bottom-level handle count.
constexpr size_t header_total_size_offset = 2 * VK_UUID_SIZE;
constexpr size_t header_deserialized_size_offset = 2 * VK_UUID_SIZE + 8;
constexpr size_t header_handle_count_offset = 2 * VK_UUID_SIZE + 16;
constexpr size_t header_handles_offset = 2 * VK_UUID_SIZE + 24;
// vkCmdCopyAccelerationStructureToMemoryKHR and ...MemoryToAccelerationStructureKHR need their
// addresses aligned to 256 bytes (VUID-...-pInfo-03740, -03742).
constexpr VkDeviceSize serialization_alignment = 256;

VkAccelerationStructureBuildGeometryInfoKHR geometry_info(const BuildInputs& inputs,
                                                          VkBuildAccelerationStructureModeKHR mode,
                                                          const AccelerationStructure* src,
                                                          const AccelerationStructure& dst,
                                                          VkDeviceAddress scratch,
                                                          std::vector<const VkAccelerationStructureGeometryKHR*>& pointers) {
    VkAccelerationStructureBuildGeometryInfoKHR info{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    info.type = inputs.type;
    info.flags = inputs.flags;
    info.mode = mode;
    info.srcAccelerationStructure = src ? src->handle() : VK_NULL_HANDLE;
    info.dstAccelerationStructure = dst.handle();
    set_geometries(info, inputs, pointers);
    info.scratchData.deviceAddress = scratch;
    return info;
}

// Structure writes (builds, copies) finished before the host or a transfer reads what they wrote.
void host_read_barrier(Device& device, VkCommandBuffer cmd) {
    barrier(device, cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
            VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR,
            VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
}

}  // namespace

RepeatedCommand AsBuilder::build_command(const BuildInputs& inputs, VkBuildAccelerationStructureModeKHR mode,
                                         const AccelerationStructure* src, AccelerationStructure& dst) {
    const VkDeviceSize scratch_size = [&] {
        const BuildSizes sizes = query_build_sizes(device_, inputs);
        return mode == VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR ? sizes.update_scratch
                                                                        : sizes.build_scratch;
    }();
    RepeatedCommand command;
    command.prepare = [this](VkCommandBuffer cmd) { cmd_build_barrier(device_, cmd); };
    // Scratch is reserved as the command is recorded: a reservation that grows the pool happens at
    // the first repetition, before this command buffer refers to the pool.
    command.record = [this, &inputs, mode, src, &dst, scratch_size](VkCommandBuffer cmd) {
        std::vector<const VkAccelerationStructureGeometryKHR*> pointers;
        auto info = geometry_info(inputs, mode, src, dst, scratch_.reserve(scratch_size), pointers);
        const VkAccelerationStructureBuildRangeInfoKHR* ranges = inputs.ranges.data();
        device_.fn().vkCmdBuildAccelerationStructuresKHR(cmd, 1, &info, &ranges);
    };
    command.stage = VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR;
    command.what = mode == VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR
                       ? "vkQueueSubmit (acceleration structure update)"
                       : "vkQueueSubmit (acceleration structure build)";
    return command;
}

void AsBuilder::build_then_write(const BuildInputs& inputs, AccelerationStructure& dst,
                                 const std::function<void()>& write) {
    const VkDeviceSize scratch_size = query_build_sizes(device_, inputs).build_scratch;
    const VkDeviceAddress scratch = scratch_.reserve(scratch_size);  // before recording: it may grow
    VkCommandBuffer cmd = commands_.begin();
    cmd_build_barrier(device_, cmd);
    std::vector<const VkAccelerationStructureGeometryKHR*> pointers;
    auto info = geometry_info(inputs, VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr, dst, scratch, pointers);
    const VkAccelerationStructureBuildRangeInfoKHR* ranges = inputs.ranges.data();
    device_.fn().vkCmdBuildAccelerationStructuresKHR(cmd, 1, &info, &ranges);
    // Host writes before vkQueueSubmit are made visible by the submission (the host write
    // ordering guarantee of vkQueueSubmit); the build reads them when it executes.
    write();
    commands_.submit_and_wait("vkQueueSubmit (acceleration structure build, inputs written after recording)");
}

double AsBuilder::build(const BuildInputs& inputs, VkBuildAccelerationStructureModeKHR mode,
                        const AccelerationStructure* src, AccelerationStructure& dst) {
    return run_once(build_command(inputs, mode, src, dst));
}

RepeatedCommand AsBuilder::batched_build_command(const std::vector<const BuildInputs*>& inputs,
                                                 const std::vector<AccelerationStructure*>& dsts, bool one_call) {
    if (inputs.size() != dsts.size()) throw std::logic_error("batched build: inputs and targets differ in count");
    const VkDeviceSize alignment = std::max<VkDeviceSize>(device_.caps().min_scratch_offset_alignment, 1);
    auto offsets = std::make_shared<std::vector<VkDeviceSize>>();
    VkDeviceSize total = 0;
    for (const BuildInputs* in : inputs) {
        offsets->push_back(total);
        total += align_up(std::max<VkDeviceSize>(query_build_sizes(device_, *in).build_scratch, 1), alignment);
    }
    RepeatedCommand command;
    command.prepare = [this](VkCommandBuffer cmd) { cmd_build_barrier(device_, cmd); };
    command.record = [this, inputs, dsts, offsets, total, one_call](VkCommandBuffer cmd) {
        const VkDeviceAddress base = scratch_.reserve(total);
        std::vector<VkAccelerationStructureBuildGeometryInfoKHR> infos;
        std::vector<const VkAccelerationStructureBuildRangeInfoKHR*> ranges;
        std::vector<std::vector<const VkAccelerationStructureGeometryKHR*>> pointers(inputs.size());
        for (size_t i = 0; i < inputs.size(); ++i) {
            infos.push_back(geometry_info(*inputs[i], VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR, nullptr,
                                          *dsts[i], base + (*offsets)[i], pointers[i]));
            ranges.push_back(inputs[i]->ranges.data());
        }
        if (one_call) {
            device_.fn().vkCmdBuildAccelerationStructuresKHR(cmd, static_cast<uint32_t>(infos.size()), infos.data(),
                                                             ranges.data());
        } else {
            for (size_t i = 0; i < infos.size(); ++i)
                device_.fn().vkCmdBuildAccelerationStructuresKHR(cmd, 1, &infos[i], &ranges[i]);
        }
    };
    command.stage = VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR;
    command.what = "vkQueueSubmit (batched acceleration structure builds)";
    return command;
}

VkDeviceSize AsBuilder::query(const AccelerationStructure& structure, VkQueryType type) {
    QueryPool pool(device_, type, 1);
    VkCommandBuffer cmd = commands_.begin();
    device_.fn().vkCmdResetQueryPool(cmd, pool.handle(), 0, 1);
    cmd_build_barrier(device_, cmd);
    VkAccelerationStructureKHR handle = structure.handle();
    device_.fn().vkCmdWriteAccelerationStructuresPropertiesKHR(cmd, 1, &handle, type, pool.handle(), 0);
    commands_.submit_and_wait("vkQueueSubmit (acceleration structure property query)");
    return pool.results(0, 1)[0];
}

RepeatedCommand AsBuilder::copy_command(const AccelerationStructure& src, AccelerationStructure& dst,
                                        VkCopyAccelerationStructureModeKHR mode) {
    RepeatedCommand command;
    command.prepare = [this](VkCommandBuffer cmd) { cmd_build_barrier(device_, cmd); };
    command.record = [this, &src, &dst, mode](VkCommandBuffer cmd) {
        VkCopyAccelerationStructureInfoKHR copy{VK_STRUCTURE_TYPE_COPY_ACCELERATION_STRUCTURE_INFO_KHR};
        copy.src = src.handle();
        copy.dst = dst.handle();
        copy.mode = mode;
        device_.fn().vkCmdCopyAccelerationStructureKHR(cmd, &copy);
    };
    command.stage = VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR;
    command.what = mode == VK_COPY_ACCELERATION_STRUCTURE_MODE_COMPACT_KHR ? "vkQueueSubmit (compaction copy)"
                                                                           : "vkQueueSubmit (clone copy)";
    return command;
}

CopiedStructure AsBuilder::compact(const AccelerationStructure& src, VkDeviceSize compacted_size,
                                   const OperationTimer& timer) {
    CopiedStructure out;
    out.structure = AccelerationStructure(device_, src.type(), compacted_size);
    out.device_seconds =
        timed(timer, "compact", copy_command(src, out.structure, VK_COPY_ACCELERATION_STRUCTURE_MODE_COMPACT_KHR));
    return out;
}

CopiedStructure AsBuilder::clone(const AccelerationStructure& src, const OperationTimer& timer) {
    CopiedStructure out;
    out.structure = AccelerationStructure(device_, src.type(), src.size());
    out.device_seconds =
        timed(timer, "clone", copy_command(src, out.structure, VK_COPY_ACCELERATION_STRUCTURE_MODE_CLONE_KHR));
    return out;
}

SerializedMemory AsBuilder::serialization_memory(const AccelerationStructure& src) {
    SerializedMemory memory;
    memory.size = query(src, VK_QUERY_TYPE_ACCELERATION_STRUCTURE_SERIALIZATION_SIZE_KHR);
    memory.buffer = Buffer(device_, memory.size + serialization_alignment,
                           VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    memory.address = align_up(memory.buffer.address(), serialization_alignment);
    memory.offset = memory.address - memory.buffer.address();
    return memory;
}

RepeatedCommand AsBuilder::serialize_command(const AccelerationStructure& src, const SerializedMemory& memory) {
    RepeatedCommand command;
    command.prepare = [this](VkCommandBuffer cmd) { cmd_build_barrier(device_, cmd); };
    command.record = [this, &src, &memory](VkCommandBuffer cmd) {
        VkCopyAccelerationStructureToMemoryInfoKHR to{VK_STRUCTURE_TYPE_COPY_ACCELERATION_STRUCTURE_TO_MEMORY_INFO_KHR};
        to.src = src.handle();
        to.dst.deviceAddress = memory.address;
        to.mode = VK_COPY_ACCELERATION_STRUCTURE_MODE_SERIALIZE_KHR;
        device_.fn().vkCmdCopyAccelerationStructureToMemoryKHR(cmd, &to);
    };
    command.finish = [this](VkCommandBuffer cmd) { host_read_barrier(device_, cmd); };
    command.stage = VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR;
    command.what = "vkQueueSubmit (serialize)";
    return command;
}

RepeatedCommand AsBuilder::deserialize_command(const SerializedMemory& memory, AccelerationStructure& dst) {
    RepeatedCommand command;
    command.prepare = [this](VkCommandBuffer cmd) { cmd_build_barrier(device_, cmd); };
    command.record = [this, &memory, &dst](VkCommandBuffer cmd) {
        VkCopyMemoryToAccelerationStructureInfoKHR from{
            VK_STRUCTURE_TYPE_COPY_MEMORY_TO_ACCELERATION_STRUCTURE_INFO_KHR};
        from.src.deviceAddress = memory.address;
        from.dst = dst.handle();
        from.mode = VK_COPY_ACCELERATION_STRUCTURE_MODE_DESERIALIZE_KHR;
        device_.fn().vkCmdCopyMemoryToAccelerationStructureKHR(cmd, &from);
    };
    command.stage = VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR;
    command.what = "vkQueueSubmit (deserialize)";
    return command;
}

SerializedStructure AsBuilder::serialize(const AccelerationStructure& src, const OperationTimer& timer) {
    SerializedStructure out;
    out.memory = serialization_memory(src);
    out.serialize_seconds = timed(timer, "serialize", serialize_command(src, out.memory));

    const auto bytes = download(device_, commands_, out.memory.buffer);
    const std::byte* header = bytes.data() + out.memory.offset;
    const size_t available = bytes.size() - out.memory.offset;
    if (available < header_handles_offset) throw std::runtime_error("serialized data shorter than its header");
    std::memcpy(out.header.driver_uuid, header, VK_UUID_SIZE);
    std::memcpy(&out.header.serialized_size, header + header_total_size_offset, sizeof(uint64_t));
    std::memcpy(&out.header.deserialized_size, header + header_deserialized_size_offset, sizeof(uint64_t));
    uint64_t handle_count = 0;
    std::memcpy(&handle_count, header + header_handle_count_offset, sizeof handle_count);
    if (handle_count > (available - header_handles_offset) / sizeof(uint64_t))
        throw std::runtime_error("serialized header lists " + std::to_string(handle_count) +
                                 " bottom-level handles, more than its " + std::to_string(available) + " bytes hold");
    out.header.blas_handles.resize(handle_count);
    if (handle_count > 0)
        std::memcpy(out.header.blas_handles.data(), header + header_handles_offset, handle_count * sizeof(uint64_t));

    VkAccelerationStructureVersionInfoKHR version{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_VERSION_INFO_KHR};
    version.pVersionData = reinterpret_cast<const uint8_t*>(header);
    VkAccelerationStructureCompatibilityKHR compatibility = VK_ACCELERATION_STRUCTURE_COMPATIBILITY_INCOMPATIBLE_KHR;
    device_.fn().vkGetDeviceAccelerationStructureCompatibilityKHR(device_.handle(), &version, &compatibility);
    out.compatible = compatibility == VK_ACCELERATION_STRUCTURE_COMPATIBILITY_COMPATIBLE_KHR;
    return out;
}

bool AsBuilder::patch_blas_handles(SerializedStructure& serialized,
                                   const std::vector<std::pair<uint64_t, uint64_t>>& patch) {
    auto& handles = serialized.header.blas_handles;
    for (auto& handle : handles) {
        if (handle == 0) continue;  // a null reference (an inactive instance) has no new handle
        const auto it = std::find_if(patch.begin(), patch.end(), [&](const auto& p) { return p.first == handle; });
        if (it == patch.end()) return false;
        handle = it->second;
    }
    if (handles.empty()) return true;
    const auto* first = reinterpret_cast<const std::byte*>(handles.data());
    upload(device_, commands_, serialized.memory.buffer, {first, handles.size() * sizeof(uint64_t)},
           serialized.memory.offset + header_handles_offset);
    return true;
}

CopiedStructure AsBuilder::deserialize(const SerializedStructure& serialized, VkAccelerationStructureTypeKHR type,
                                       const OperationTimer& timer) {
    CopiedStructure out;
    out.structure = AccelerationStructure(device_, type, serialized.header.deserialized_size);
    out.device_seconds = timed(timer, "deserialize", deserialize_command(serialized.memory, out.structure));
    return out;
}

SerializationResult AsBuilder::serialize_round_trip(const AccelerationStructure& src, const OperationTimer& timer) {
    SerializationResult result;
    SerializedStructure serialized = serialize(src, timer);
    result.serialized_size = serialized.memory.size;
    result.serialize_seconds = serialized.serialize_seconds;
    std::memcpy(result.header_driver_uuid, serialized.header.driver_uuid, VK_UUID_SIZE);
    result.header_driver_uuid_matches =
        std::memcmp(serialized.header.driver_uuid, device_.caps().driver_uuid, VK_UUID_SIZE) == 0;
    result.header_size_matches = serialized.header.serialized_size == result.serialized_size;
    result.compatible = serialized.compatible;
    if (!result.compatible || serialized.header.deserialized_size == 0) return result;
    auto copied = deserialize(serialized, src.type(), timer);
    result.deserialized = std::move(copied.structure);
    result.deserialize_seconds = copied.device_seconds;
    return result;
}

double AsBuilder::timed(const OperationTimer& timer, const char* operation, const RepeatedCommand& command) {
    return timer ? timer(operation, command) : run_once(command);
}

double AsBuilder::run_once(const RepeatedCommand& command) {
    return run(command, 1).device_seconds.at(0);
}

RepetitionTimes AsBuilder::run(const RepeatedCommand& command, uint32_t repetitions) {
    return run_repetitions(device_, commands_, command, repetitions);
}

double AsBuilder::plain_loop(const RepeatedCommand& command, uint32_t repetitions) {
    return run_plain_loop(device_, commands_, command, repetitions);
}

}  // namespace asb::vk
