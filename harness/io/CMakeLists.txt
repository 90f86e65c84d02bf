add_library(asb_io STATIC atomic_file.cpp)
target_include_directories(asb_io PUBLIC ${CMAKE_SOURCE_DIR}/harness)
