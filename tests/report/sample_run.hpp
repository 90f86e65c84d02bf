// Test data for the report stage: a RunResult with every field set, and field-by-field equality.
#pragma once

#include <string>

#include "result/run_result.hpp"

namespace asb::report::testing {

// Every field of every nested structure holds a value different from its default.
result::RunResult make_full_run();

// A small case with the given verdict and reason, nothing else measured.
result::CaseResult make_case(const std::string& name, const std::string& tier, result::Verdict verdict,
                             const std::string& reason = {});

// GoogleTest failures for every field that differs; doubles must match bit for bit.
void expect_same_run(const result::RunResult& expected, const result::RunResult& actual);

}  // namespace asb::report::testing
