# The layering, written where the build declares it: for every target of a stage folder, its
# sources, what it links (LINK_LIBRARIES: what it sees), what it passes on (INTERFACE_LINK_LIBRARIES;
# $<LINK_ONLY:...> is linked but not seen), and ASB_MUST_NOT_SEE. tests/layering/check_layering.py
# reads ${CMAKE_BINARY_DIR}/layering.json and checks every #include in harness/ against it.
#
# asb_write_layering(OUTPUT STAGES stage...): stages in data-flow order, lowest first.
function(asb_json_list out)
  set(items "")
  foreach(item IN LISTS ARGN)
    string(REPLACE "\\" "\\\\" item "${item}")
    string(REPLACE "\"" "\\\"" item "${item}")
    list(APPEND items "\"${item}\"")
  endforeach()
  list(JOIN items ", " joined)
  set(${out} "[${joined}]" PARENT_SCOPE)
endfunction()

function(asb_target_property_list out target property)
  get_target_property(value ${target} ${property})
  if(NOT value)
    set(value "")
  endif()
  asb_json_list(json ${value})
  set(${out} "${json}" PARENT_SCOPE)
endfunction()

function(asb_write_layering output)
  asb_json_list(stages_json ${ARGN})
  set(json "{\"stages\": ${stages_json}, \"targets\": {}, \"imported\": {}}")
  set(seen_imported "")
  foreach(stage IN LISTS ARGN)
    get_property(targets DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${stage}" PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target IN LISTS targets)
      get_target_property(type ${target} TYPE)
      if(NOT type MATCHES "LIBRARY$|EXECUTABLE")
        continue()
      endif()
      get_target_property(source_dir ${target} SOURCE_DIR)
      file(RELATIVE_PATH source_dir "${CMAKE_SOURCE_DIR}" "${source_dir}")
      asb_target_property_list(sources ${target} SOURCES)
      asb_target_property_list(links ${target} LINK_LIBRARIES)
      asb_target_property_list(interface ${target} INTERFACE_LINK_LIBRARIES)
      asb_target_property_list(forbidden ${target} ASB_MUST_NOT_SEE)
      asb_target_property_list(includes ${target} INCLUDE_DIRECTORIES)
      string(JSON json SET "${json}" targets ${target}
             "{\"stage\": \"${stage}\", \"source_dir\": \"${source_dir}\", \"sources\": ${sources},
               \"link_libraries\": ${links}, \"interface_link_libraries\": ${interface},
               \"include_directories\": ${includes}, \"must_not_see\": ${forbidden}}")
    endforeach()
  endforeach()
  # Imported targets pass on what they link too (Vulkan::Headers, nlohmann_json, ...).
  foreach(target IN ITEMS Vulkan::Headers Vulkan::Vulkan nlohmann_json::nlohmann_json CLI11::CLI11 glm::glm
                          tinyobjloader::tinyobjloader Boost::headers benchmark::benchmark Threads::Threads)
    if(TARGET ${target})
      asb_target_property_list(interface ${target} INTERFACE_LINK_LIBRARIES)
      string(JSON json SET "${json}" imported ${target} "{\"interface_link_libraries\": ${interface}}")
    endif()
  endforeach()
  file(CONFIGURE OUTPUT "${output}" CONTENT "${json}\n" @ONLY)
endfunction()
