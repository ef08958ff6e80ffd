cmake_minimum_required(VERSION 3.16)
project(fusion VERSION 0.1.0 LANGUAGES CXX)

# Layout and layering: ../DESIGN.md (copied to docs/DESIGN.md). Dependencies point downwards only:
# components -> runtime -> (Fast DDS, yaml-cpp); components -> core maths -> Eigen.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FUSION_BUILD_TESTS "Build the tests" ON)
option(FUSION_BUILD_EXAMPLES "Build the examples" ON)
option(FUSION_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ON)
# Warnings are errors in project code: on by default and in CI (scripts/dev test sets it); off
# for a consumer whose compiler warns where GCC 12 does not.
option(FUSION_WERROR "Treat warnings in project code as errors" ON)
# Target CPU for the maths. Fixed-size Eigen code needs AVX2/FMA to meet the benchmark targets
# (the 16-state covariance predict is 1.8 us with SSE2 only, 0.64 us with -march=native here).
# It is a PUBLIC compile option of the core libraries, so every target and every installed
# consumer that links them is compiled for the same vector width: Eigen's alignment of
# fixed-size objects must agree across translation units. Set it empty for a portable build
# (e.g. a distribution package), or to a named level such as x86-64-v3 for a fleet of machines.
# "native" is resolved at configure time to this CPU's x86-64 level (cmake/FusionMarch.cmake), so
# the installed package names the level it was built for, never "native".
set(FUSION_MARCH "native" CACHE STRING "Value of -march for all project code (empty: compiler default; native: this CPU's x86-64 level)")
include(cmake/FusionMarch.cmake)
fusion_resolve_march()

# libFuzzer harnesses (tests/fuzz, run by tests/fuzz/run.sh): every project target instrumented
# for coverage and built with AddressSanitizer and UndefinedBehaviorSanitizer, except the
# libraries of FUSION_FUZZ_PLAIN (estimators, simulation, the live-view server: no input of a
# harness is parsed there), compiled plain at -O1 (they took half the instrumented build's time:
# ins_ekf.cpp 39 s instrumented, 17 s plain). Needs clang.
option(FUSION_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
if(FUSION_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FUSION_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (tests/fuzz/run.sh does)")
  endif()
  add_compile_options(-O1 -gline-tables-only -fno-omit-frame-pointer
                      -fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(FUSION_FUZZ_PLAIN estimation nav ins sim live runlog)
endif()

include(GNUInstallDirs)
include(cmake/FusionTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(idl)
add_subdirectory(core)
add_subdirectory(components)
add_subdirectory(apps)

# enable_testing() before any add_test(): the examples register theirs (label "example").
if(FUSION_BUILD_TESTS)
  enable_testing()
endif()
if(FUSION_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FUSION_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FUSION_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FUSION_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- install and package config: find_package(fusion) from an install prefix ----
include(CMakePackageConfigHelpers)
set(FUSION_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fusion)
install(EXPORT fusionTargets NAMESPACE fusion:: DESTINATION ${FUSION_CMAKE_DIR})
configure_package_config_file(cmake/fusionConfig.cmake.in ${CMAKE_BINARY_DIR}/fusionConfig.cmake
                              INSTALL_DESTINATION ${FUSION_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/fusionConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/fusionConfig.cmake ${CMAKE_BINARY_DIR}/fusionConfigVersion.cmake
        DESTINATION ${FUSION_CMAKE_DIR})
