add_executable(test_model
  test_json_document.cpp
  test_case_loader.cpp
  test_round_trip.cpp
  test_schema.cpp
)
target_link_libraries(test_model PRIVATE asb_model nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_model PRIVATE
  ASBENCH_CASES_DIR="${CMAKE_SOURCE_DIR}/cases"
  ASBENCH_MODEL_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(test_model PROPERTIES LABELS unit)
