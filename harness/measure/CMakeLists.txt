# Timing statistics and adaptive repetition. No Vulkan, no JSON.
add_library(asb_measure STATIC statistics.cpp repeat.cpp run_noise.cpp interleaved.cpp)
find_package(Boost 1.74 REQUIRED)
target_link_libraries(asb_measure PRIVATE Boost::headers)
target_include_directories(asb_measure PUBLIC ${CMAKE_SOURCE_DIR}/harness)
