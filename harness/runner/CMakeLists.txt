# The runner: orchestrates one case through every stage, and the asbench command line.

add_library(asb_runner STATIC
  device_pool.cpp
  case_runner.cpp
  metric_timing.cpp
  reference_cache.cpp
  step_structures.cpp
  step_trace.cpp
  step_updates.cpp
  step_conclude.cpp
  coverage.cpp)
target_include_directories(asb_runner PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_runner PUBLIC asb_probes asb_vulkan asb_reference asb_compare asb_measure asb_scene asb_model
                                        asb_io asb_result Threads::Threads)

# Worker processes per case (fork, pipe, timeouts); results cross the pipe as results.json.
add_library(asb_isolation STATIC isolation.cpp)
target_include_directories(asb_isolation PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_isolation PUBLIC asb_runner asb_report asb_baseline)

add_executable(asbench main.cpp)
target_link_libraries(asbench PRIVATE asb_isolation asb_runner asb_report asb_baseline CLI11::CLI11)
target_compile_definitions(asbench PRIVATE
  ASBENCH_DEFAULT_SPIRV_DIR="${ASBENCH_SPIRV_DIR}"
  ASBENCH_DEFAULT_SOURCE_DIR="${ASBENCH_SOURCE_DIR}"
  ASBENCH_VERSION="${PROJECT_VERSION}")
add_dependencies(asbench asb_spirv)
set_target_properties(asbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Every perf case's timed metrics as Google Benchmarks (manual time from GPU timestamps).
add_executable(asbench_benchmark benchmark_main.cpp)
target_link_libraries(asbench_benchmark PRIVATE asb_runner asb_baseline benchmark::benchmark)
target_compile_definitions(asbench_benchmark PRIVATE
  ASBENCH_DEFAULT_SPIRV_DIR="${ASBENCH_SPIRV_DIR}"
  ASBENCH_DEFAULT_SOURCE_DIR="${ASBENCH_SOURCE_DIR}")
add_dependencies(asbench_benchmark asb_spirv)
set_target_properties(asbench_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
