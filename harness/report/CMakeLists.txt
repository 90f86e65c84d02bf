# The report stage: results.json, summary.md, junit.xml, report.html, progress output, merge.
add_library(asb_report STATIC
  detail.cpp
  results_json.cpp
  summary.cpp
  junit.cpp
  html_page.cpp
  html_text.cpp
  html_summary.cpp
  html_timings.cpp
  html_stress.cpp
  html_ab.cpp
  html_sizes.cpp
  html_tables.cpp
  html_assets.cpp
  folder.cpp
  run_folder.cpp
  merge.cpp
  progress.cpp)
target_include_directories(asb_report PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_report PUBLIC asb_result PRIVATE asb_json nlohmann_json::nlohmann_json)
