# Worker processes per case (fork, socket, timeouts); results cross the socket as results.json.
add_library(asb_isolation STATIC frames.cpp process.cpp case_budget.cpp case_worker.cpp interleave.cpp)
target_include_directories(asb_isolation PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_isolation PUBLIC asb_runner PRIVATE asb_report)

# The test hooks behind a link seam: the shipped asbench links none; asbench_testing reads them
# from the environment (isolation/test_hooks.hpp).
add_library(asb_test_hooks_none STATIC test_hooks_none.cpp)
target_link_libraries(asb_test_hooks_none PUBLIC asb_model asb_scene asb_probe_record)
add_library(asb_test_hooks_environment STATIC test_hooks_environment.cpp)
target_link_libraries(asb_test_hooks_environment PUBLIC asb_model asb_scene asb_probe_record)
