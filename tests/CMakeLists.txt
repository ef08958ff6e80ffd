find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(unit)

# find_package(fusion) from an install prefix, proven by building a consumer project against it.
add_test(NAME install_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -DMARCH=${FUSION_MARCH_RESOLVED} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
# FUSION_MARCH=native on x86-64 (a named level) and on aarch64 (a stand-in compiler: no -march).
add_test(NAME march_resolution
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/march-test -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/test_march.cmake)
set_tests_properties(march_resolution PROPERTIES LABELS install TIMEOUT 60)
add_subdirectory(component)
add_subdirectory(integration)
add_subdirectory(ros2_probe)
add_subdirectory(mcap_interop)
add_subdirectory(live_view)
add_subdirectory(system)

# The libFuzzer harnesses (tests/fuzz): a clang build of its own under <build>/fuzz (instrumented,
# ASan + UBSan), then 20 s per harness from the committed corpus; a finding fails the test.
# Skipped (77) where clang or libFuzzer is missing; the README's test command installs both.
add_test(NAME fuzz_harnesses COMMAND ${CMAKE_COMMAND} -E env FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz
                                     bash ${PROJECT_SOURCE_DIR}/tests/fuzz/run.sh 20)
# COST: started first, so that its clang build overlaps the long tests instead of following them.
set_tests_properties(fuzz_harnesses PROPERTIES LABELS fuzz TIMEOUT 1800 SKIP_RETURN_CODE 77 COST 10000)
