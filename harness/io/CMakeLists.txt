# The lowest stage: files written atomically, and the spellings of numbers, hex, names and JSON
# pointers that every stage shares. No JSON library.
add_library(asb_io STATIC atomic_file.cpp json_pointer.cpp text_format.cpp digest.cpp checked_file.cpp bounded_read.cpp)
find_library(ASBENCH_XXHASH_LIBRARY xxhash REQUIRED)
find_path(ASBENCH_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
target_include_directories(asb_io SYSTEM PRIVATE ${ASBENCH_XXHASH_INCLUDE_DIR})
target_link_libraries(asb_io PRIVATE ${ASBENCH_XXHASH_LIBRARY})
target_include_directories(asb_io PUBLIC ${CMAKE_SOURCE_DIR}/harness)

# The JSON layer: documents parsed with the position of every value, and typed readers that
# report problems by JSON pointer. Its headers include nlohmann/json: link it PRIVATE.
add_library(asb_json STATIC json_document.cpp json_reader.cpp json_cursor.cpp)
target_include_directories(asb_json PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_json PUBLIC asb_io nlohmann_json::nlohmann_json)
