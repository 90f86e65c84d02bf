# The scene fuzzer: the generator (valid cases, deterministic), the shrinker and the campaign
# against fake oracles (unit); `asbench fuzz` on the machine's device (e2e).
add_executable(test_fuzz test_generate.cpp test_shrink.cpp test_campaign.cpp)
target_link_libraries(test_fuzz PRIVATE asb_fuzz GTest::gtest_main)
gtest_discover_tests(test_fuzz PROPERTIES LABELS unit)

# validate_fifty_seeds takes minutes on lavapipe here (slow); validate_ten_seeds is its quick form.
foreach(name IN ITEMS bad_options_are_rejected corrupted_instance_is_shrunk same_seed_same_findings
                     update_after_serialization_validates validate_fifty_seeds validate_ten_seeds)
  add_test(NAME e2e.fuzz_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_e2e.sh $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${name})
  set(labels e2e)
  if(NOT name STREQUAL "bad_options_are_rejected")
    list(APPEND labels device)
  endif()
  if(name STREQUAL "validate_fifty_seeds" OR name STREQUAL "same_seed_same_findings")
    list(APPEND labels slow)
  endif()
  set_tests_properties(e2e.fuzz_${name} PROPERTIES TIMEOUT 600 LABELS "${labels}" SKIP_RETURN_CODE 77
                       ENVIRONMENT "ASBENCH_TESTING=$<TARGET_FILE:asbench_testing>")
endforeach()
