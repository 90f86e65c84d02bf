add_executable(test_compare test_compare.cpp test_candidates.cpp test_positions.cpp test_ray_arguments.cpp)
target_link_libraries(test_compare PRIVATE asb_compare GTest::gtest_main)
target_include_directories(test_compare PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../reference)
gtest_discover_tests(test_compare PROPERTIES LABELS unit)

add_executable(test_stated test_stated.cpp)
target_link_libraries(test_stated PRIVATE asb_compare asb_model GTest::gtest_main)
target_include_directories(test_stated PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../reference)
gtest_discover_tests(test_stated PROPERTIES LABELS unit)

add_executable(test_reports test_reports.cpp)
target_link_libraries(test_reports PRIVATE asb_compare GTest::gtest_main)
target_include_directories(test_reports PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../reference)
gtest_discover_tests(test_reports PROPERTIES LABELS unit)

add_executable(test_precision test_precision.cpp)
target_link_libraries(test_precision PRIVATE asb_compare GTest::gtest_main)
target_include_directories(test_precision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../reference)
gtest_discover_tests(test_precision PROPERTIES LABELS unit)
