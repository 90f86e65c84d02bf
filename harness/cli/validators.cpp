#include "cli/validators.hpp"

#include <string>

#include "cli/cli.hpp"

namespace asb::cli {

CLI::Validator finite_range(double low, double high) {
    return CLI::Validator(
        [low, high](std::string& text) -> std::string {
            auto value = parse_number(text);
            if (!value || *value < low || *value > high)
                return "expected a finite number from " + std::to_string(low) + " to " + std::to_string(high) +
                       ", got \"" + text + "\"";
            return {};
        },
        "NUMBER in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
}

}  // namespace asb::cli
