# Each stage's tests live in tests/<stage>/ and register themselves with ctest.
#
# Labels (README.md, "Tests"): each test says what it is and needs, and carries its folder's name
# (ctest -L report, ctest -L install, ...), given here as a directory label so that it also
# reaches the tests gtest_discover_tests adds (its PROPERTIES cannot pass a list of labels):
#   unit     fast, no Vulkan device, no browser (every GoogleTest suite, docs, version, labels)
#   e2e      drives the asbench binary (e2e, robustness, install)
#   browser  opens the HTML report in headless Chromium
#   device   needs the machine's Vulkan device (lavapipe in CI)
#   slow     takes over 5 s here
#   integration  a library on the machine's Vulkan device, not through the binary (tests/vulkan)
file(GLOB stage_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS stage_test_dirs)
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
    get_filename_component(stage "${dir}" NAME)
    set_property(DIRECTORY "${dir}" APPEND PROPERTY LABELS "${stage}")
  endif()
endforeach()
