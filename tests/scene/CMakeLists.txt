add_executable(test_scene test_scene.cpp test_aimed_sampling.cpp test_scene_layout.cpp test_scene_files.cpp test_assimp_files.cpp test_counts.cpp)
target_link_libraries(test_scene PRIVATE asb_scene GTest::gtest_main)
gtest_discover_tests(test_scene PROPERTIES LABELS unit)

# The scene benchmarks live in bench/scene; they are built from here.
add_executable(bench_scene ${CMAKE_SOURCE_DIR}/bench/scene/bench_scene.cpp)
target_link_libraries(bench_scene PRIVATE asb_scene benchmark::benchmark)
