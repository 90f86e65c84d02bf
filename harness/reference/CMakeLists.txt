# The CPU reference tracer (double precision, Morton-ordered BVH, multithreaded over rays).
add_library(asb_reference STATIC bvh.cpp decode.cpp reference.cpp serialize.cpp)
target_include_directories(asb_reference PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_reference PUBLIC Threads::Threads)
