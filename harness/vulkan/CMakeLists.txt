# The Vulkan layer: device context, resources, acceleration structures, ray-tracing
# pipelines. Functions are loaded by volk (Debian's libvulkan-volk-dev) into a per-device
# table, so several devices can live in one process without global function pointers.
add_library(asb_vulkan STATIC
  context.cpp
  resources.cpp
  acceleration.cpp
  pipeline.cpp
  pipeline_graphics.cpp
  repeated.cpp
  as_builder.cpp
  query_readback.cpp
  required_limits.cpp
  model_values.cpp
  /usr/include/volk.c)
target_include_directories(asb_vulkan PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_compile_definitions(asb_vulkan PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(asb_vulkan PUBLIC Vulkan::Headers asb_scene PRIVATE asb_io ${CMAKE_DL_LIBS})
set_source_files_properties(/usr/include/volk.c PROPERTIES COMPILE_OPTIONS "-w")
# `VkFoo foo{VK_STRUCTURE_TYPE_FOO}` value-initializes the remaining members by design.
target_compile_options(asb_vulkan PUBLIC -Wno-missing-field-initializers)
