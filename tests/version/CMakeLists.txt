# asbench --version (version.sh says what each checks). No device.
#   version.prints_fields: the version, the source tree's commit, the build type, the Vulkan headers.
#   version.commit_script: git_commit.cmake's unknown / hash / hash-dirty in scratch repositories
#     (skipped without git).
add_test(NAME version.prints_fields
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/version.sh prints_fields $<TARGET_FILE:asbench> ${CMAKE_SOURCE_DIR}
                 ${PROJECT_VERSION} $<CONFIG> ${Vulkan_VERSION})
add_test(NAME version.commit_script
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/version.sh commit_script ${CMAKE_COMMAND}
                 ${CMAKE_SOURCE_DIR}/harness/cli/git_commit.cmake)
set_tests_properties(version.prints_fields version.commit_script PROPERTIES TIMEOUT 60 LABELS unit)
set_tests_properties(version.commit_script PROPERTIES SKIP_RETURN_CODE 77)
