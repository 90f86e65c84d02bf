# labels.every_test_is_labelled: every test is unit, e2e or browser; unit tests need no device and
# are not slow (check_labels.py). No device.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME labels.every_test_is_labelled
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_labels.py ${CMAKE_CTEST_COMMAND} ${CMAKE_BINARY_DIR})
  set_tests_properties(labels.every_test_is_labelled PROPERTIES TIMEOUT 60 LABELS unit)
endif()
