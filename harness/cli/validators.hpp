// Option checks shared by the subcommands' command lines.
#pragma once

#include <CLI/CLI.hpp>

namespace asb::cli {

// A number in [low, high], and finite: CLI11's Range lets NaN through (every comparison is false).
CLI::Validator finite_range(double low, double high);

}  // namespace asb::cli
