# The scene fuzzer: random valid cases from the model's types, the shrinker, failure signatures
# and the campaign loop. Above the runner in the data flow (it makes model cases and reads
# verdicts), but with no Vulkan: the command line gives it the function that runs cases.
add_library(asb_fuzz STATIC generate.cpp geometry_math.cpp signature.cpp shrink.cpp shrink_candidates.cpp campaign.cpp)
target_include_directories(asb_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/harness)
target_link_libraries(asb_fuzz PUBLIC asb_model asb_result)
# Generated cases must be identical on every machine: no fused multiply-add contraction.
target_compile_options(asb_fuzz PRIVATE -ffp-contract=off)
