// Repeated device commands, for timing: k repetitions of one command in one submission, each
// between two timestamps, with the barrier that valid usage needs between one repetition and the
// next (they write the same destination and scratch). Builds, copies and traces are all timed
// through this one place, so every timing means the same thing: the device's time for the
// command, with the device kept busy (measure/repeat.hpp says why).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "vulkan/resources.hpp"

namespace asb::vk {

struct RepeatedCommand {
    // Recorded before each repetition, outside its timestamps (clearing records); may be empty.
    std::function<void(VkCommandBuffer)> prepare;
    // The timed command.
    std::function<void(VkCommandBuffer)> record;
    // Recorded after each repetition, outside its timestamps: the barrier that orders it before
    // the next repetition and before whatever the submission does afterwards.
    std::function<void(VkCommandBuffer)> finish;
    // The stage the command's work runs in; the closing timestamp waits for it. The opening
    // timestamp waits for every earlier command (ALL_COMMANDS), so that a repetition's interval
    // holds its own work only.
    VkPipelineStageFlags stage = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
    const char* what = "repeated command";  // named in VkResult errors
};

struct RepetitionTimes {
    std::vector<double> device_seconds;  // one per repetition
    double cpu_seconds = 0;              // recording, submitting and waiting, for the whole submission
    double busy_streak_seconds = 0;      // Device::busy_streak_seconds() once it finished
};

// Records `repetitions` repetitions (each: prepare, timestamp, record, timestamp, finish) into
// one command buffer, submits it and waits.
RepetitionTimes run_repetitions(Device& device, Commands& commands, const RepeatedCommand& command,
                                uint32_t repetitions);

// A plain loop, the cross-check of run_repetitions: the same repetitions in one command buffer with
// one timestamp before the first and one after the last; returns the mean device seconds per
// repetition (the barriers between repetitions included, as in any back-to-back loop).
double run_plain_loop(Device& device, Commands& commands, const RepeatedCommand& command, uint32_t repetitions);

}  // namespace asb::vk
