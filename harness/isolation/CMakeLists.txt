# Worker processes per case (fork, socket, timeouts); results cross the socket as results.json.
add_library(asb_isolation STATIC isolation.cpp)
target_include_directories(asb_isolation PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_isolation PUBLIC asb_runner asb_report)
