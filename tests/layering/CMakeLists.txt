# The layering of harness/ against the build's own declaration of it (harness/layering.cmake writes
# layering.json from every stage target's target_link_libraries). No device, no build outputs.
#   layering.includes_follow_the_link_graph: every #include in harness/ is of a target the file's
#     target sees; no target sees a later stage, nor what its ASB_MUST_NOT_SEE names.
#   layering.check_detects_bad_includes: the same check fails, naming the place, on Vulkan in
#     reference/ and compare/, JSON in vulkan/, a runner header in model/ and report/, and on the
#     matching bad links, applied in memory.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(check_layering ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py)
  add_test(NAME layering.includes_follow_the_link_graph
           COMMAND ${check_layering} check ${CMAKE_BINARY_DIR}/layering.json ${CMAKE_SOURCE_DIR})
  add_test(NAME layering.check_detects_bad_includes
           COMMAND ${check_layering} self-check ${CMAKE_BINARY_DIR}/layering.json ${CMAKE_SOURCE_DIR})
  set_tests_properties(layering.includes_follow_the_link_graph layering.check_detects_bad_includes
                       PROPERTIES TIMEOUT 60 LABELS unit)
endif()
