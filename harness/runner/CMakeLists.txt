# The runner: one case through every stage, as named steps (case_steps.hpp), and the device pool.
add_library(asb_runner STATIC
  device_pool.cpp
  case_runner.cpp
  metric_timing.cpp
  reference_cache.cpp
  memory_estimate.cpp
  step_structures.cpp
  step_copies.cpp
  step_queries.cpp
  step_trace.cpp
  step_updates.cpp
  step_conclude.cpp
  coverage.cpp)
target_include_directories(asb_runner PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_runner PUBLIC asb_probes asb_vulkan asb_reference asb_compare asb_measure asb_scene asb_model
                                        asb_result PRIVATE asb_io Threads::Threads)
