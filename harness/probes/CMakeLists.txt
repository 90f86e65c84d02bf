# Probes: the record layout (record.hpp, pure), which SPIR-V variants a case needs, and the
# device side that binds them and traces a batch.
add_library(asb_probes STATIC shader_variants.cpp tracer.cpp tracer_query.cpp query_stages.cpp)
target_include_directories(asb_probes PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_probes PUBLIC asb_probe_record asb_model asb_vulkan)

# The record layout alone (no Vulkan), for the comparator that judges the records.
add_library(asb_probe_record INTERFACE record.hpp)
target_include_directories(asb_probe_record INTERFACE ${CMAKE_SOURCE_DIR}/harness)
