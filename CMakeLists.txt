cmake_minimum_required(VERSION 3.25)
project(asbench VERSION 0.2.0
        DESCRIPTION "Tests and benchmarks of Vulkan ray-tracing acceleration structures"
        LANGUAGES C CXX)

# Release by default: timings are the product.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ASBENCH_WERROR "Treat warnings as errors" OFF)
option(ASBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASBENCH_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(ASBENCH_STATIC_RUNTIME "Link libstdc++ and libgcc statically (scripts/bundle)" OFF)

add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wall;-Wextra;-Wpedantic;-Wshadow;-Wnon-virtual-dtor;-Wcast-align>")
if(ASBENCH_WERROR)
  add_compile_options(-Werror)
endif()
if(ASBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ASBENCH_STATIC_RUNTIME)
  add_link_options(-static-libstdc++ -static-libgcc)
endif()

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
find_program(SPIRV_OPT spirv-opt REQUIRED)
# The position-fetch probes are patched at the SPIR-V level (shaders/position_fetch.py).
find_program(SPIRV_AS spirv-as REQUIRED)
find_program(SPIRV_DIS spirv-dis REQUIRED)
find_program(PYTHON3 python3 REQUIRED)

# Where the binary finds its SPIR-V and cases unless told otherwise: these build-tree paths are
# only the last fallback (harness/cli/locations.cpp); an installed binary looks relative to itself.
set(ASBENCH_SPIRV_DIR "${CMAKE_BINARY_DIR}/spirv")
set(ASBENCH_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

# Installed layout: bin/asbench, share/asbench/{spirv,cases,baselines}, share/doc/asbench/README.md.
include(GNUInstallDirs)
set(ASBENCH_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/asbench")
file(RELATIVE_PATH ASBENCH_INSTALL_DATA_FROM_BIN "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/asbench")
install(DIRECTORY cases baselines DESTINATION "${ASBENCH_INSTALL_DATADIR}")
install(FILES README.md LICENSE DESTINATION "${CMAKE_INSTALL_DOCDIR}")

add_subdirectory(shaders)
add_subdirectory(harness)

if(ASBENCH_FUZZ)
  add_subdirectory(fuzz)
endif()

enable_testing()
include(GoogleTest)
add_subdirectory(tests)
