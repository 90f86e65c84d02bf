# Opens the HTML report in headless Chromium (Debian package chromium): plots drawn, no script
# errors, the expected tables, nothing fetched; leaves screenshots in this build folder. Runs cases on
# the machine's Vulkan device (lavapipe in CI). Skipped (exit 77) when Chromium is not installed.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME browser.report_renders
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.py $<TARGET_FILE:asbench>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
  set_tests_properties(browser.report_renders PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
