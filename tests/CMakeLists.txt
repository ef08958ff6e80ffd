find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(unit)

# find_package(fusion) from an install prefix, proven by building a consumer project against it.
add_test(NAME install_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
add_subdirectory(component)
add_subdirectory(integration)
add_subdirectory(system)
