# libFuzzer harnesses (clang only): configured by tests/fuzz/run.sh with -DFUSION_FUZZ=ON, which
# instruments every project target but FUSION_FUZZ_PLAIN's (fuzzer coverage, AddressSanitizer,
# UndefinedBehaviorSanitizer).
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
function(fusion_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name})
endfunction()
add_custom_target(fuzzers)
fusion_fuzzer(fuzz_launch LIBS fusion::runtime ${fusion_components})
target_compile_definitions(fuzz_launch PRIVATE
                           FUSION_FUZZ_LAUNCH_NAME="${PROJECT_SOURCE_DIR}/tests/launch/fuzz.yaml")
fusion_fuzzer(fuzz_scenario LIBS fusion::scenario)
fusion_fuzzer(fuzz_table LIBS fusion::sensorlog)
fusion_fuzzer(fuzz_rinex LIBS fusion::gnss)
fusion_fuzzer(fuzz_mcap LIBS fusion::mcap)
fusion_fuzzer(fuzz_receivers LIBS fusion::gnss)
fusion_fuzzer(fuzz_wire LIBS fusion::runtime fusion::sensors fusion::msgs)
target_include_directories(fuzz_wire PRIVATE ${PROJECT_SOURCE_DIR}/core/runtime/src)
