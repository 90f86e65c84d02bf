add_executable(test_reference test_reference.cpp test_decode_formats.cpp)
target_link_libraries(test_reference PRIVATE asb_reference GTest::gtest_main)
target_include_directories(test_reference PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(test_reference PROPERTIES LABELS unit)

add_executable(bench_reference bench_reference.cpp)
target_link_libraries(bench_reference PRIVATE asb_reference benchmark::benchmark)
target_include_directories(bench_reference PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
