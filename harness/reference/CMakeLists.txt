# The CPU reference tracer (double precision, SAH BVH, multithreaded over rays).
add_library(asb_reference STATIC decode.cpp reference.cpp serialize.cpp)
target_include_directories(asb_reference PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_reference PUBLIC Threads::Threads)
