add_executable(test_stress test_stress_cases.cpp)
target_link_libraries(test_stress PRIVATE asb_model asb_scene GTest::gtest_main)
target_compile_definitions(test_stress PRIVATE
  ASBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ASBENCH_STRESS_CASES_DIR="${CMAKE_SOURCE_DIR}/cases/stress")
gtest_discover_tests(test_stress PROPERTIES LABELS unit)
