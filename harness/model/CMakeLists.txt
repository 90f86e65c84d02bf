add_library(asb_model STATIC
  case_model.cpp
  expectation.cpp
  generator_specs.cpp
  case_loader.cpp
  load_keys.cpp
  load_values.cpp
  load_geometry.cpp
  load_structures.cpp
  load_rays.cpp
  load_ray_arguments.cpp
  load_launch.cpp
  load_expect.cpp
  load_reports.cpp
  load_sbt_check.cpp
  load_cross_checks.cpp
  case_writer.cpp
  case_files.cpp
  binary_array.cpp
  load_binary.cpp
  load_observability.cpp
  load_positions.cpp
)
target_include_directories(asb_model PUBLIC ${CMAKE_SOURCE_DIR}/harness)
# SHA-256 of binary array files through OpenSSL's libcrypto (Debian's libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(asb_model PRIVATE asb_json nlohmann_json::nlohmann_json OpenSSL::Crypto)
