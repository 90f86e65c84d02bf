# The command line: one file per subcommand, over every stage. The executables asbench and
# asbench_benchmark (every timed metric of the perf cases as a Google Benchmark).
add_library(asb_cli STATIC
  locations.cpp
  case_selection.cpp
  cmd_run.cpp
  cmd_measure.cpp
  cmd_compare.cpp
  cmd_cache.cpp
  stop_signal.cpp
  cmd_baseline.cpp
  cmd_results.cpp
  cmd_fuzz.cpp
  fuzz_output.cpp
  validators.cpp)
target_include_directories(asb_cli PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_cli PUBLIC asb_isolation asb_runner asb_report asb_baseline asb_model asb_fuzz CLI11::CLI11
  PRIVATE asb_scene asb_io nlohmann_json::nlohmann_json)
target_compile_definitions(asb_cli PRIVATE
  ASBENCH_DEFAULT_SPIRV_DIR="${ASBENCH_SPIRV_DIR}"
  ASBENCH_DEFAULT_SOURCE_DIR="${ASBENCH_SOURCE_DIR}"
  ASBENCH_INSTALL_DATA_FROM_BIN="${ASBENCH_INSTALL_DATA_FROM_BIN}"
  ASBENCH_VERSION="${PROJECT_VERSION}")

# The git commit for --version: written at configure time, and rewritten by asb_git_commit (which
# runs at every build) when the commit or the dirty state changes. Without git: "unknown".
find_package(Git QUIET)
set(ASBENCH_GIT_COMMIT_HEADER "${CMAKE_CURRENT_BINARY_DIR}/generated/asbench_git_commit.hpp")
set(git_commit_command ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${ASBENCH_GIT_COMMIT_HEADER}
    -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/git_commit.cmake)
execute_process(COMMAND ${git_commit_command})
add_custom_target(asb_git_commit COMMAND ${git_commit_command} BYPRODUCTS ${ASBENCH_GIT_COMMIT_HEADER} VERBATIM)

# asb_cli_executable(NAME MAIN LIBRARY...): an executable of the build folder's top, with --version.
function(asb_cli_executable name main)
  add_executable(${name} ${main} version.cpp)
  target_link_libraries(${name} PRIVATE asb_cli ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(${name} PRIVATE ASBENCH_VERSION="${PROJECT_VERSION}" ASBENCH_BUILD_TYPE="$<CONFIG>")
  add_dependencies(${name} asb_spirv asb_git_commit)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

asb_cli_executable(asbench main.cpp asb_test_hooks_none)
# The same command line with the fault-injection hooks the tests drive (isolation/test_hooks.hpp):
# never installed, never shipped.
asb_cli_executable(asbench_testing main.cpp asb_test_hooks_environment)
asb_cli_executable(asbench_benchmark benchmark_main.cpp asb_test_hooks_none benchmark::benchmark)

install(TARGETS asbench asbench_benchmark RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
