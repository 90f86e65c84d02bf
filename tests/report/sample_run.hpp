// Test data for the report stage: a RunResult with every field set, and field-by-field equality.
#pragma once

#include <string>

#include "runner/run_result.hpp"

namespace asb::report::testing {

// Every field of every nested structure holds a value different from its default.
runner::RunResult make_full_run();

// A small case with the given verdict and reason, nothing else measured.
runner::CaseResult make_case(const std::string& name, const std::string& tier, runner::Verdict verdict,
                             const std::string& reason = {});

// GoogleTest failures for every field that differs; doubles must match bit for bit.
void expect_same_run(const runner::RunResult& expected, const runner::RunResult& actual);

}  // namespace asb::report::testing
