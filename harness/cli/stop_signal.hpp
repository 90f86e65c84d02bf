// The signal (SIGINT, SIGTERM, SIGHUP) that asked a command to stop: run, compare and fuzz keep
// the cases done so far and write their report marked incomplete.
#pragma once

#include <csignal>

namespace asb::cli {

// 0 while no signal has asked to stop; otherwise its number.
extern volatile std::sig_atomic_t stop_signal;

// Without SA_RESTART, so that a wait for a worker wakes up at once. SIGHUP (a closed terminal or
// an SSH session gone) stops like SIGINT. Install before any worker exists, so that none is
// orphaned by a ^C.
void install_stop_handlers();

}  // namespace asb::cli
