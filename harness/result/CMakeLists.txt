# The run data model: every case's verdict, builds, timings and ledger, and the device identity.
# Written by the runner, read and written by the report, the baseline and merge. No Vulkan, no JSON.
add_library(asb_result STATIC run_result.cpp)
target_include_directories(asb_result PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_result PUBLIC asb_compare asb_measure)
