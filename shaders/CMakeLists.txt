# Probes are compiled at build time: glslangValidator (Vulkan 1.2 SPIR-V), then spirv-val,
# then spirv-opt -O. Each variant is its own output with a depfile, so changing one shader
# (or an include) rebuilds only the modules that use it.
#
# Variant names: <stem>.<stage>[.builtins][.cullmask][.log][.culling].spv, matching
# harness/probes/shader_variants.cpp.

set(ASBENCH_SHADER_TARGET_ENV vulkan1.2)
set(spirv_outputs "")

function(asb_shader_variant source stage_ext)
  set(options "")
  set(suffix "")
  foreach(define IN LISTS ARGN)
    list(APPEND options "-D${define}=1")
    if(define STREQUAL "PROBE_BUILTINS")
      string(APPEND suffix ".builtins")
    elseif(define STREQUAL "PROBE_CULL_MASK")
      string(APPEND suffix ".cullmask")
    elseif(define STREQUAL "PROBE_LOG")
      string(APPEND suffix ".log")
    elseif(define STREQUAL "PRIMITIVE_CULLING")
      string(APPEND suffix ".culling")
    endif()
  endforeach()
  get_filename_component(stem "${source}" NAME_WE)
  set(name "${stem}.${stage_ext}${suffix}")
  set(raw "${CMAKE_CURRENT_BINARY_DIR}/raw/${name}.spv")
  set(out "${ASBENCH_SPIRV_DIR}/${name}.spv")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/raw" "${ASBENCH_SPIRV_DIR}"
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env ${ASBENCH_SHADER_TARGET_ENV} ${options}
            --depfile "${raw}.d" -o "${raw}" "${CMAKE_CURRENT_SOURCE_DIR}/${source}"
    COMMAND ${SPIRV_VAL} --target-env ${ASBENCH_SHADER_TARGET_ENV} "${raw}"
    COMMAND ${SPIRV_OPT} -O --target-env=${ASBENCH_SHADER_TARGET_ENV} "${raw}" -o "${out}"
    COMMAND ${SPIRV_VAL} --target-env ${ASBENCH_SHADER_TARGET_ENV} "${out}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${source}"
    DEPFILE "${raw}.d"
    COMMENT "SPIR-V ${name}"
    VERBATIM)
  set(spirv_outputs ${spirv_outputs} "${out}" PARENT_SCOPE)
endfunction()

# Ray generation: plain, recording built-ins, and with primitive culling (Skip* ray flags).
asb_shader_variant(probe.rgen rgen)
asb_shader_variant(probe.rgen rgen PROBE_BUILTINS)
asb_shader_variant(probe.rgen rgen PRIMITIVE_CULLING)
asb_shader_variant(probe.rgen rgen PROBE_BUILTINS PRIMITIVE_CULLING)

# Miss and closest-hit: plain, built-ins, built-ins with gl_CullMaskEXT.
foreach(pair IN ITEMS "probe.rmiss;rmiss" "probe.rchit;rchit")
  list(GET pair 0 src)
  list(GET pair 1 ext)
  asb_shader_variant(${src} ${ext})
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS)
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS PROBE_CULL_MASK)
endforeach()

# Any-hit and intersection: additionally with the invocation log.
foreach(pair IN ITEMS "probe.rahit;rahit" "probe.rint;rint")
  list(GET pair 0 src)
  list(GET pair 1 ext)
  asb_shader_variant(${src} ${ext})
  asb_shader_variant(${src} ${ext} PROBE_LOG)
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS)
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS PROBE_LOG)
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS PROBE_CULL_MASK)
  asb_shader_variant(${src} ${ext} PROBE_BUILTINS PROBE_CULL_MASK PROBE_LOG)
endforeach()



# Ray query: the loop of ray_query_loop.glsl in compute, vertex, fragment, raygen and
# closest-hit, each plain and with the invocation log; the fragment stage's full-screen
# triangle and the closest-hit stage's trigger ray.
foreach(pair IN ITEMS "probe.comp;comp" "query_vertex.vert;vert" "query_fragment.frag;frag"
                      "query_raygen.rgen;rgen" "query_closest_hit.rchit;rchit")
  list(GET pair 0 src)
  list(GET pair 1 ext)
  asb_shader_variant(${src} ${ext})
  asb_shader_variant(${src} ${ext} PROBE_LOG)
endforeach()
asb_shader_variant(query_fullscreen.vert vert)
asb_shader_variant(query_trigger.rgen rgen)
asb_shader_variant(query_trigger.rmiss rmiss)
add_custom_target(asb_spirv ALL DEPENDS ${spirv_outputs})
# Only this build's variants, not whatever else lies in the spirv folder.
install(FILES ${spirv_outputs} DESTINATION "${ASBENCH_INSTALL_DATADIR}/spirv")
