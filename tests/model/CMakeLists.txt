add_executable(test_model
  test_json_document.cpp
  test_case_loader.cpp
  test_round_trip.cpp
  test_schema.cpp
  test_packed_arrays.cpp
  test_binary_arrays.cpp
  test_load_warnings.cpp
)
target_link_libraries(test_model PRIVATE asb_model nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_model PRIVATE
  ASBENCH_CASES_DIR="${CMAKE_SOURCE_DIR}/cases"
  ASBENCH_MODEL_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(test_model PROPERTIES LABELS unit)

# cases/schema.json against the loader with Debian's python3-jsonschema: the shipped cases, and
# single-mistake mutants of a case that both must reject (or that only the loader can).
add_test(NAME model.schema_mutants
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_schema_mutants.py $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR})
set_tests_properties(model.schema_mutants PROPERTIES LABELS unit)

# The JSON reader's speed on a big positions array (not a test: run it by hand, see its header).
add_executable(bench_json_reader bench_json_reader.cpp)
target_link_libraries(bench_json_reader PRIVATE asb_model asb_json benchmark::benchmark)
