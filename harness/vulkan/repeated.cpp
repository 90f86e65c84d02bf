#include "vulkan/repeated.hpp"

#include <chrono>
#include <stdexcept>

namespace asb::vk {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RepetitionTimes run_repetitions(Device& device, Commands& commands, const RepeatedCommand& command,
                                uint32_t repetitions) {
    if (repetitions == 0) throw std::logic_error("run_repetitions: zero repetitions");
    Timestamps timestamps(device, repetitions);
    const auto start = std::chrono::steady_clock::now();
    VkCommandBuffer cmd = commands.begin();
    timestamps.reset(cmd);
    for (uint32_t i = 0; i < repetitions; ++i) {
        if (command.prepare) command.prepare(cmd);
        const uint32_t interval = timestamps.begin(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
        command.record(cmd);
        timestamps.end(cmd, interval, command.stage);
        if (command.finish) command.finish(cmd);
    }
    commands.submit_and_wait(command.what);
    RepetitionTimes times;
    times.cpu_seconds = seconds_since(start);
    times.device_seconds = timestamps.seconds();
    times.busy_streak_seconds = device.busy_streak_seconds();
    return times;
}

double run_plain_loop(Device& device, Commands& commands, const RepeatedCommand& command, uint32_t repetitions) {
    if (repetitions == 0) throw std::logic_error("run_plain_loop: zero repetitions");
    Timestamps timestamps(device, 1);
    VkCommandBuffer cmd = commands.begin();
    timestamps.reset(cmd);
    const uint32_t interval = timestamps.begin(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
    for (uint32_t i = 0; i < repetitions; ++i) {
        if (command.prepare) command.prepare(cmd);
        command.record(cmd);
        if (command.finish) command.finish(cmd);
    }
    timestamps.end(cmd, interval, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
    commands.submit_and_wait(command.what);
    return timestamps.seconds().at(0) / static_cast<double>(repetitions);
}

}  // namespace asb::vk
