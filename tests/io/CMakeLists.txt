add_executable(test_io test_text_format.cpp test_json_reader.cpp test_json_fields.cpp test_checked_file.cpp)
target_link_libraries(test_io PRIVATE asb_json GTest::gtest_main)
gtest_discover_tests(test_io PROPERTIES LABELS unit)
