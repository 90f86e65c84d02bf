add_executable(test_baseline test_baseline.cpp)
target_link_libraries(test_baseline PRIVATE asb_baseline GTest::gtest_main)
gtest_discover_tests(test_baseline PROPERTIES LABELS unit)
