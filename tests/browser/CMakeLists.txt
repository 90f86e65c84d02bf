# Opens the HTML report in headless Chromium (Debian package chromium): plots drawn, no script
# errors, the expected tables, nothing fetched; leaves screenshots in this build folder. Runs cases on
# the machine's Vulkan device (lavapipe in CI). Skipped (exit 77) when Chromium is not installed.
#   browser.report_renders: the one-run page of a run and a page comparing two runs.
#   browser.detects_broken_pages: the checks fail broken copies of a page (script error, undrawn
#     canvas, no Chart.js, a web image, a fetch) with the right message.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(test_and_mode IN ITEMS report_renders:report detects_broken_pages:self-check)
    string(REPLACE ":" ";" parts "${test_and_mode}")
    list(GET parts 0 test_name)
    list(GET parts 1 mode)
    add_test(NAME browser.${test_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.py ${mode}
                     $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${test_name})
    set_tests_properties(browser.${test_name} PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
  endforeach()
endif()
