# One component in a Node against fake topics (real DDS on loopback, the test's own domain).
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(test_example_components test_example_components.cpp)
target_link_libraries(test_example_components PRIVATE fusion::runtime ${fusion_components}
                                                      GTest::gtest_main)
target_include_directories(test_example_components PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
fusion_warnings(test_example_components)
gtest_discover_tests(test_example_components DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component
                     TIMEOUT 120)

add_executable(test_drivers test_drivers.cpp)
target_link_libraries(test_drivers PRIVATE fusion::runtime ${fusion_components} GTest::gtest_main)
target_include_directories(test_drivers PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_drivers PRIVATE FUSION_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
                           FUSION_TEST_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/tests/launch")
fusion_warnings(test_drivers)
gtest_discover_tests(test_drivers DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component TIMEOUT 120)

# The synchronizer's batches against fake topics (real DDS on loopback, the test's own domain).
add_executable(test_synchronizer test_synchronizer.cpp)
target_link_libraries(test_synchronizer PRIVATE fusion::runtime ${fusion_components}
                                                GTest::gtest_main)
target_include_directories(test_synchronizer PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
fusion_warnings(test_synchronizer)
gtest_discover_tests(test_synchronizer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component
                     TIMEOUT 120)

# A malformed payload on a reader's topic (a participant of the test's own, Fast DDS directly).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
add_executable(test_undecodable test_undecodable.cpp)
target_link_libraries(test_undecodable PRIVATE fusion::runtime ${fusion_components} fastrtps
                                               GTest::gtest_main)
target_include_directories(test_undecodable PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
fusion_warnings(test_undecodable)
gtest_discover_tests(test_undecodable DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component TIMEOUT 120)

# Every component type has its own folder components/<type>/ whose README ends with the reference
# that `fusion components <type> --markdown` prints (FUSION_README_REFRESH=1 rewrites it).
add_executable(test_component_readmes test_component_readmes.cpp)
target_link_libraries(test_component_readmes PRIVATE fusion::runtime ${fusion_components}
                                                     GTest::gtest_main)
target_compile_definitions(test_component_readmes
                           PRIVATE FUSION_COMPONENTS_DIR="${PROJECT_SOURCE_DIR}/components")
fusion_warnings(test_component_readmes)
gtest_discover_tests(test_component_readmes DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component
                     TIMEOUT 60)

# The FusionCommand layout, packed by the master and unpacked by a local (components/common).
add_executable(test_fusion_command_layout test_fusion_command_layout.cpp)
target_link_libraries(test_fusion_command_layout PRIVATE fusion_component_common GTest::gtest_main)
fusion_warnings(test_fusion_command_layout)
gtest_discover_tests(test_fusion_command_layout DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component
                     TIMEOUT 60)

# Inside a node a component gets writers only for the roles it declares as published.
add_executable(test_writer_rights test_writer_rights.cpp)
target_link_libraries(test_writer_rights PRIVATE fusion::runtime ${fusion_components}
                                                 GTest::gtest_main)
target_include_directories(test_writer_rights PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_writer_rights
                           PRIVATE FUSION_TEST_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/tests/launch")
fusion_warnings(test_writer_rights)
gtest_discover_tests(test_writer_rights DISCOVERY_TIMEOUT 60 PROPERTIES LABELS component TIMEOUT 120)
