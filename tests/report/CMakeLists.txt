add_executable(test_report
  sample_run.cpp
  results_json_test.cpp
  summary_test.cpp
  junit_test.cpp
  html_test.cpp
  progress_test.cpp
  merge_test.cpp
  folder_test.cpp)
target_include_directories(test_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_report PRIVATE asb_report nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_report PROPERTIES LABELS unit)

add_executable(bench_report bench_report.cpp sample_run.cpp)
target_include_directories(bench_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# sample_run.cpp (the shared test data) also holds GoogleTest comparisons.
target_link_libraries(bench_report PRIVATE asb_report benchmark::benchmark GTest::gtest)
