# The Vulkan layer (harness/vulkan) on the machine's device (lavapipe in CI), under
# VK_LAYER_KHRONOS_validation: every test fails on any validation message. Labels: integration
# (a library on the device, not the binary) and device, the latter as a directory label so that
# it reaches the tests gtest_discover_tests adds (its PROPERTIES take one label).
add_executable(test_vulkan test_vulkan.cpp test_as_builder.cpp test_query_readback.cpp)
target_link_libraries(test_vulkan PRIVATE asb_vulkan GTest::gtest_main)
target_include_directories(test_vulkan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/reference)
gtest_discover_tests(test_vulkan PROPERTIES LABELS integration TIMEOUT 120)
set_property(DIRECTORY APPEND PROPERTY LABELS device)
