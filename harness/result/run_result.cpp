// The names of result::Verdict (declared in result/run_result.hpp), as the result and baseline
// files spell them.
#include <array>
#include <utility>

#include "result/run_result.hpp"

namespace asb::result {
namespace {

constexpr std::array<std::pair<Verdict, std::string_view>, 8> verdict_names{{
    {Verdict::passed, "passed"},
    {Verdict::failed, "failed"},
    {Verdict::skipped, "skipped"},
    {Verdict::error, "error"},
    {Verdict::crashed, "crashed"},
    {Verdict::timed_out, "timed_out"},
    {Verdict::expected_failure, "expected_failure"},
    {Verdict::unexpected_pass, "unexpected_pass"},
}};

}  // namespace

std::string_view to_string(Verdict verdict) {
    for (const auto& [value, name] : verdict_names)
        if (value == verdict) return name;
    return "unknown";
}

std::optional<Verdict> verdict_from_string(std::string_view name) {
    for (const auto& [value, known] : verdict_names)
        if (known == name) return value;
    return std::nullopt;
}

}  // namespace asb::result
