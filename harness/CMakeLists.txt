# One library per stage, in data-flow order. Each stage depends only on the stages before it:
# what a target links is what its files may include (tests/layering checks it, from layering.json).
set(ASB_STAGES io model scene vulkan probes reference compare measure result baseline report runner isolation fuzz cli)
foreach(stage IN LISTS ASB_STAGES)
  add_subdirectory(${stage})
endforeach()

# Whatever they link, the reference and the comparator never see Vulkan, and the Vulkan layer never
# sees JSON.
set_property(TARGET asb_reference asb_compare PROPERTY ASB_MUST_NOT_SEE Vulkan::Headers Vulkan::Vulkan asb_vulkan asb_probes)
set_property(TARGET asb_vulkan PROPERTY ASB_MUST_NOT_SEE nlohmann_json::nlohmann_json asb_json)

include(layering.cmake)
asb_write_layering("${CMAKE_BINARY_DIR}/layering.json" ${ASB_STAGES})
