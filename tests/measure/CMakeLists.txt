add_executable(test_measure test_measure.cpp)
target_link_libraries(test_measure PRIVATE asb_measure GTest::gtest_main)
gtest_discover_tests(test_measure PROPERTIES LABELS unit)

add_executable(bench_measure bench_measure.cpp)
target_link_libraries(bench_measure PRIVATE asb_measure benchmark::benchmark)

add_executable(test_run_noise test_run_noise.cpp)
target_link_libraries(test_run_noise PRIVATE asb_measure GTest::gtest_main)
gtest_discover_tests(test_run_noise PROPERTIES LABELS unit)
