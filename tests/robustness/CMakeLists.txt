# Robustness of `asbench run` on the machine's Vulkan device (lavapipe in CI): worker isolation
# (crash, hang, out of memory), SIGINT, the quick tier under validation, shards and merge; plus
# unit tests of the isolation helpers.
foreach(name IN ITEMS crash_and_hang_are_recorded out_of_memory_is_named interrupt_writes_incomplete_report
                      terminate_writes_incomplete_report no_isolation_matches_isolation
                      quick_tier_validates_clean shards_merge_to_every_case_once)
  add_test(NAME robustness.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robustness.sh $<TARGET_FILE:asbench_testing> ${CMAKE_SOURCE_DIR} ${name})
  set_tests_properties(robustness.${name} PROPERTIES TIMEOUT 600 LABELS "e2e;device;slow")
endforeach()

add_executable(test_robustness test_isolation.cpp)
target_link_libraries(test_robustness PRIVATE asb_isolation asb_test_hooks_environment GTest::gtest_main)
gtest_discover_tests(test_robustness PROPERTIES LABELS unit)
