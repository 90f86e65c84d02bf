# libFuzzer targets; built only with -DASBENCH_FUZZ=ON and clang:
#   cmake -S . -B build-fuzz -G Ninja -DASBENCH_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   ninja -C build-fuzz fuzz_case_loader && build-fuzz/fuzz/fuzz_case_loader tests/model/good_cases
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "ASBENCH_FUZZ needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()
# Instrument the library under test too, so the fuzzer sees its coverage.
target_compile_options(asb_model PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
target_compile_options(asb_json PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
add_executable(fuzz_case_loader fuzz_case_loader.cpp)
target_compile_options(fuzz_case_loader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_case_loader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_case_loader PRIVATE asb_model)
