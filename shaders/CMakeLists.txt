# Probes are compiled at build time: glslangValidator (Vulkan 1.2 SPIR-V), then spirv-val,
# then spirv-opt -O. Each variant is its own output with a depfile, so changing one shader
# (or an include) rebuilds only the modules that use it.
#
# Variant names: <stem>.<stage>[.builtins][.cullmask][.log][.culling][.positions].spv, matching
# harness/probes/shader_variants.cpp.
#
# Position-fetch variants (PROBE_POSITIONS): Debian 12's glslang 12 cannot compile
# GL_EXT_ray_tracing_position_fetch and its SPIRV-Tools 2023.1 do not know the SPIR-V extension, so
# the probe is compiled with a stand-in that glslang knows, validated by spirv-val as such, and
# position_fetch.py rewrites the stand-in (spirv-dis, then spirv-as with raw words for the
# capability, built-in and instruction). spirv-opt is not run on them: it rejects the unknown
# capability, and optimizing the stand-in first would fold or inline it away.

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
    elseif(define STREQUAL "PROBE_POSITIONS")
      string(APPEND suffix ".positions")
    endif()
  endforeach()
  get_filename_component(stem "${source}" NAME_WE)
  set(name "${stem}.${stage_ext}${suffix}")
  set(raw "${CMAKE_CURRENT_BINARY_DIR}/raw/${name}.spv")
  set(out "${ASBENCH_SPIRV_DIR}/${name}.spv")
  set(depends "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
  if("PROBE_POSITIONS" IN_LIST ARGN)
    set(patch "${CMAKE_CURRENT_SOURCE_DIR}/position_fetch.py")
    set(finish COMMAND ${PYTHON3} "${patch}" --spirv-dis ${SPIRV_DIS} --spirv-as ${SPIRV_AS}
               --target-env ${ASBENCH_SHADER_TARGET_ENV} "${raw}" "${out}")
    list(APPEND depends "${patch}")
    set(comment " (position fetch)")
  else()
    set(finish COMMAND ${SPIRV_OPT} -O --target-env=${ASBENCH_SHADER_TARGET_ENV} "${raw}" -o "${out}"
               COMMAND ${SPIRV_VAL} --target-env ${ASBENCH_SHADER_TARGET_ENV} "${out}")
    set(comment "")
  endif()
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/raw" "${ASBENCH_SPIRV_DIR}"
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env ${ASBENCH_SHADER_TARGET_ENV} ${options}
            --depfile "${raw}.d" -o "${raw}" "${CMAKE_CURRENT_SOURCE_DIR}/${source}"
    COMMAND ${SPIRV_VAL} --target-env ${ASBENCH_SHADER_TARGET_ENV} "${raw}"
    ${finish}
    DEPENDS ${depends}
    DEPFILE "${raw}.d"
    COMMENT "SPIR-V ${name}${comment}"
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
# Closest-hit recording the fetched positions of its triangle hit.
asb_shader_variant(probe.rchit rchit PROBE_POSITIONS)
asb_shader_variant(probe.rchit rchit PROBE_BUILTINS PROBE_POSITIONS)
asb_shader_variant(probe.rchit rchit PROBE_BUILTINS PROBE_CULL_MASK PROBE_POSITIONS)

# Any-hit and intersection: additionally with the invocation log; any-hit also recording the
# fetched positions of its triangle candidates. Each define set is written once, "," between
# defines ("-": none).
foreach(pair IN ITEMS "probe.rahit;rahit" "probe.rint;rint")
  list(GET pair 0 src)
  list(GET pair 1 ext)
  foreach(set IN ITEMS "-" "PROBE_LOG" "PROBE_BUILTINS" "PROBE_BUILTINS,PROBE_LOG" "PROBE_BUILTINS,PROBE_CULL_MASK"
                       "PROBE_BUILTINS,PROBE_CULL_MASK,PROBE_LOG")
    set(defines "")
    if(NOT set STREQUAL "-")
      string(REPLACE "," ";" defines "${set}")
    endif()
    asb_shader_variant(${src} ${ext} ${defines})
    if(src STREQUAL "probe.rahit")
      asb_shader_variant(${src} ${ext} ${defines} PROBE_POSITIONS)
    endif()
  endforeach()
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
  asb_shader_variant(${src} ${ext} PROBE_POSITIONS)
  asb_shader_variant(${src} ${ext} PROBE_LOG PROBE_POSITIONS)
endforeach()
asb_shader_variant(query_fullscreen.vert vert)
asb_shader_variant(query_trigger.rgen rgen)
asb_shader_variant(query_trigger.rmiss rmiss)
add_custom_target(asb_spirv ALL DEPENDS ${spirv_outputs})
# Only this build's variants, not whatever else lies in the spirv folder.
install(FILES ${spirv_outputs} DESTINATION "${ASBENCH_INSTALL_DATADIR}/spirv")
