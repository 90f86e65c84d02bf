# The runner's pieces that need no device: the memory estimate and its refusal, the required
# limits, the host-side helpers of run_case (features, metric names, stress metrics, the reference
# cache), coverage.
add_executable(test_runner test_memory_estimate.cpp test_required_limits.cpp test_runner_helpers.cpp
  test_needed_features.cpp)
target_link_libraries(test_runner PRIVATE asb_runner GTest::gtest_main)
target_include_directories(test_runner PRIVATE ${CMAKE_SOURCE_DIR}/tests/scene ${CMAKE_SOURCE_DIR}/tests/reference)
gtest_discover_tests(test_runner PROPERTIES LABELS unit)
