# The house's size limits, measured by scripts/code-size (universal-ctags). No device.
#   house.harness_within_size_limits: no file in harness/ over 900 lines, no function over 150.
#   house.code_size_reports_over_limit: with a 20-line function limit the same tool names
#     run_case (56 lines when written) and exits 1, so the limit check can fail.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME house.harness_within_size_limits
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/code-size harness
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  add_test(NAME house.code_size_reports_over_limit
           COMMAND sh -c "out=$(\"$0\" scripts/code-size --function-lines 20 harness/runner/case_runner.cpp); \
rc=$?; echo \"$out\"; [ $rc -eq 1 ] && echo \"$out\" | grep -q 'run_case: [0-9]* lines (over 20)'"
                   ${Python3_EXECUTABLE}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(house.harness_within_size_limits house.code_size_reports_over_limit
                       PROPERTIES TIMEOUT 60 LABELS unit)
endif()
