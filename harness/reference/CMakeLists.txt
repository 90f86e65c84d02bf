# The CPU reference tracer (double precision, Morton-ordered BVH, multithreaded over rays).
add_library(asb_reference STATIC
    aabb_box.cpp aabb_sphere.cpp bvh.cpp candidates.cpp decode.cpp reference.cpp sample.cpp
    positions.cpp scene_build.cpp serialize.cpp trace.cpp trace_ray.cpp triangle.cpp walk.cpp watertight.cpp)
target_include_directories(asb_reference PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_reference PUBLIC asb_scene asb_model asb_io PRIVATE Threads::Threads)
# The reference never reads errno: without it, a square root is the one instruction rather than a
# call guarded for negative arguments (results are the same, bit for bit; measured 1-2% faster).
target_compile_options(asb_reference PRIVATE -fno-math-errno)
