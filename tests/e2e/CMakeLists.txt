# End-to-end tests of the asbench binary on the machine's Vulkan device (lavapipe in CI).
foreach(name IN ITEMS devices smoke_passes smoke_corrupted_fails bad_case_is_rejected missing_case_file
                     ledger_skips_unneeded_work ledger_second_run_uses_caches identical_blas_is_built_once
                     identical_pipeline_is_created_once
                     stress_ci_subset_matches_lavapipe_baseline compare_same_device_contains_one
                     compare_throttled_b_is_slower)
  add_test(NAME e2e.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set_tests_properties(e2e.${name} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "ASBENCH_TESTING=$<TARGET_FILE:asbench_testing>" SKIP_RETURN_CODE 77)
endforeach()
