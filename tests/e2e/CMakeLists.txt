# End-to-end tests of the asbench binary on the machine's Vulkan device (lavapipe in CI); the
# input-error tests stop before a device is opened. Labels: e2e; device where a device is used;
# slow where the test takes over 5 s on lavapipe.
set(e2e_without_device bad_case_is_rejected missing_case_file measure_bad_input binary_batch_validates)
set(e2e_slow ledger_second_run_uses_caches stress_ci_subset_matches_lavapipe_baseline compare_same_device_contains_one
             compare_throttled_b_is_slower benchmark_smoke)
foreach(name IN ITEMS devices smoke_passes smoke_corrupted_fails bad_case_is_rejected missing_case_file
                     ledger_skips_unneeded_work ledger_second_run_uses_caches identical_blas_is_built_once
                     identical_pipeline_is_created_once
                     stress_ci_subset_matches_lavapipe_baseline compare_same_device_contains_one
                     compare_throttled_b_is_slower reference_cache_corruption_is_caught
                     oversized_case_is_skipped_with_its_estimate benchmark_smoke
                     unsupported_builds_are_skipped measure_mesh_table measure_bad_input
                     bare_case_name_missing_mesh binary_batch_validates binary_batch_runs
                     position_fetch_is_checked any_hit_log_overflow_is_a_failure)
  add_test(NAME e2e.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set(labels e2e)
  if(NOT name IN_LIST e2e_without_device)
    list(APPEND labels device)
  endif()
  if(name IN_LIST e2e_slow)
    list(APPEND labels slow)
  endif()
  set_tests_properties(e2e.${name} PROPERTIES TIMEOUT 300 LABELS "${labels}"
                       ENVIRONMENT "ASBENCH_TESTING=$<TARGET_FILE:asbench_testing>;ASBENCH_BENCHMARK=$<TARGET_FILE:asbench_benchmark>"
                       SKIP_RETURN_CODE 77)
endforeach()

# Stated expectations: the Amber ports pass, and each catches a wrong statement (an oracle
# disagreement) and a wrong device value (a failure).
foreach(name IN ITEMS amber_ports_pass amber_mutations_barycentrics amber_mutations_basic amber_mutations_basic2
                     amber_mutations_flags_accept_first amber_mutations_flags_culling
                     amber_mutations_flags_force_non_opaque amber_mutations_flags_force_opaque
                     amber_mutations_flags_skip_chit amber_mutations_rt_sample)
  add_test(NAME e2e.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stated.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set_tests_properties(e2e.${name} PROPERTIES TIMEOUT 300 LABELS "e2e;device"
                       ENVIRONMENT "ASBENCH_TESTING=$<TARGET_FILE:asbench_testing>" SKIP_RETURN_CODE 77)
endforeach()

# Per-ray and raw traceRayEXT arguments (tests/e2e/ray_arguments.sh): the quick cases under the
# validation layer, and a device-side change of one ray's argument that the comparison catches.
foreach(name IN ITEMS ray_arguments_cases_pass ray_arguments_mutation_caught)
  add_test(NAME e2e.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ray_arguments.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set(labels e2e device)
  if(name STREQUAL "ray_arguments_mutation_caught")
    list(APPEND labels slow)  # five runs: 11 s on lavapipe here
  endif()
  set_tests_properties(e2e.${name} PROPERTIES TIMEOUT 300 LABELS "${labels}"
                       ENVIRONMENT "ASBENCH_TESTING=$<TARGET_FILE:asbench_testing>" SKIP_RETURN_CODE 77)
endforeach()
