# The comparator: device records against the reference's acceptable outcomes.
add_library(asb_compare STATIC compare.cpp positions.cpp stated.cpp)
target_include_directories(asb_compare PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_compare PUBLIC asb_reference asb_probe_record PRIVATE asb_io asb_model)
