# Opens the HTML report in headless Chromium (Debian package chromium) through the DevTools
# protocol: plots drawn with error bars that match results.json, stress series as curves, the
# first screen, collapsed and filterable tables, the page's height, no script errors, nothing
# fetched; leaves first-screen screenshots in this build folder. Skipped (exit 77) when Chromium is
# not installed, except where CI=1 or ASBENCH_REQUIRE_BROWSER=1 (.ci/run): there it fails.
#   browser.report_renders: pages of two runs on the machine's Vulkan device (lavapipe in CI), one
#     with made-up failures, and the side-by-side page of the committed reference runs.
#   browser.detects_broken_pages: the checks fail broken copies of the reference page (script
#     error, undrawn canvas, no Chart.js, a web image, a fetch, missing or wrong error bars, points
#     without lines, a page too tall, an open long table, a broken filter) with the right message.
# About 40 s each on a loaded 2-core machine: the timeout leaves a wide margin.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(test_and_mode IN ITEMS report_renders:report detects_broken_pages:self-check)
    string(REPLACE ":" ";" parts "${test_and_mode}")
    list(GET parts 0 test_name)
    list(GET parts 1 mode)
    add_test(NAME browser.${test_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.py ${mode}
                     $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${test_name})
    set_tests_properties(browser.${test_name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS "browser;device;slow")
  endforeach()
endif()
