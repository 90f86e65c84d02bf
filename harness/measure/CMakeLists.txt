# Timing statistics and adaptive repetition. No Vulkan, no JSON.
add_library(asb_measure STATIC statistics.cpp repeat.cpp)
target_include_directories(asb_measure PUBLIC ${CMAKE_SOURCE_DIR}/harness)
