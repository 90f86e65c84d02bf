# install.quick_tier_runs_from_the_install: `cmake --install` to a scratch prefix, then the quick
# tier run from there on the machine's Vulkan device (lavapipe in CI), traced with strace to show
# that nothing in the source or build tree is touched (install.sh says how).
add_test(NAME install.quick_tier_runs_from_the_install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${CMAKE_COMMAND} ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} $<CONFIG>)
set_tests_properties(install.quick_tier_runs_from_the_install PROPERTIES TIMEOUT 600 LABELS "e2e;device;slow")
