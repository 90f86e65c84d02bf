add_library(asb_model STATIC
  case_model.cpp
  generator_specs.cpp
  case_loader.cpp
  case_writer.cpp
  case_files.cpp
)
target_include_directories(asb_model PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_model PRIVATE asb_json nlohmann_json::nlohmann_json)
