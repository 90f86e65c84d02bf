#include "cli/stop_signal.hpp"

#include <initializer_list>

namespace asb::cli {

volatile std::sig_atomic_t stop_signal = 0;

namespace {
void on_stop_signal(int signal_number) {
    stop_signal = signal_number;
}
}  // namespace

void install_stop_handlers() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) sigaction(signal_number, &action, nullptr);
}

}  // namespace asb::cli
