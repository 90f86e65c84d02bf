# Robustness of `asbench run` on the machine's Vulkan device (lavapipe in CI): worker isolation
# (crash, hang, out of memory), SIGINT, the quick tier under validation, shards and merge; plus
# unit tests of the isolation helpers.
foreach(name IN ITEMS crash_and_hang_are_recorded out_of_memory_is_named interrupt_writes_incomplete_report
                      terminate_writes_incomplete_report hangup_writes_incomplete_report no_isolation_matches_isolation
                      quick_tier_validates_clean shards_merge_to_every_case_once)
  add_test(NAME robustness.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robustness.sh $<TARGET_FILE:asbench_testing> ${CMAKE_SOURCE_DIR} ${name})
  set_tests_properties(robustness.${name} PROPERTIES TIMEOUT 600 LABELS "e2e;device;slow" SKIP_RETURN_CODE 77)
endforeach()

# Faults around a run (a killed parent, concurrent runs, a damaged baseline, an unusable reports
# folder) and mistakes that once gave a green run (tests/robustness/faults.sh, mistakes.sh).
foreach(name IN ITEMS parent_kill_leaves_readable_run concurrent_runs_keep_both_reports damaged_baseline_fails_fast
                      unusable_reports_folder_fails_fast)
  add_test(NAME robustness.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set_tests_properties(robustness.${name} PROPERTIES TIMEOUT 600 LABELS "e2e;device;slow")
endforeach()
set(mistakes_without_device selection_mistakes_exit_2 option_mistakes_exit_2 missing_probes_exit_3
                            unbounded_inputs_are_refused)
foreach(name IN ITEMS mesh_mistakes_fail optional_mesh_skips_unless_required selection_mistakes_exit_2
                      option_mistakes_exit_2 merge_of_missing_shard_is_incomplete incomplete_run_makes_no_baseline
                      missing_probes_exit_3 unbounded_inputs_are_refused
                      unreadable_file_under_a_folder_is_an_error_of_its_own)
  add_test(NAME robustness.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mistakes.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  if(name IN_LIST mistakes_without_device)
    set_tests_properties(robustness.${name} PROPERTIES TIMEOUT 300 LABELS "e2e")
  else()
    set_tests_properties(robustness.${name} PROPERTIES TIMEOUT 300 LABELS "e2e;device")
  endif()
endforeach()

add_executable(test_robustness test_isolation.cpp)
target_link_libraries(test_robustness PRIVATE asb_isolation asb_test_hooks_environment GTest::gtest_main)
gtest_discover_tests(test_robustness PROPERTIES LABELS unit)
