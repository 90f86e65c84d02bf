# Baselines per device and driver: the model, JSON files (written atomically) and the comparison
# of a run with them. The JSON library stays private to the .cpp files.
add_library(asb_baseline STATIC baseline.cpp baseline_json.cpp)
target_include_directories(asb_baseline PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_baseline PUBLIC asb_measure asb_result PRIVATE asb_io nlohmann_json::nlohmann_json)
