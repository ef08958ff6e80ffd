# Several components over real DDS on loopback, in separate processes started by `fusion launch`.
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(test_launch_processes test_launch_processes.cpp)
target_link_libraries(test_launch_processes PRIVATE fusion::runtime ${fusion_components}
                                                    GTest::gtest_main)
target_include_directories(test_launch_processes PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_launch_processes PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_TEST_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/tests/launch")
add_dependencies(test_launch_processes fusion)
fusion_warnings(test_launch_processes)
# These tests SIGKILL nodes and check /dev/shm for segments nobody owns; the check is machine-wide,
# so they never run concurrently with each other (other tests never kill processes).
gtest_discover_tests(test_launch_processes DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration
                     TIMEOUT 120 RESOURCE_LOCK fusion_dds_processes)

# sim -> synchronizer -> recorder, byte-identical in one process, two processes and at 10x.
add_executable(test_sync_determinism test_sync_determinism.cpp)
target_link_libraries(test_sync_determinism PRIVATE GTest::gtest_main)
target_include_directories(test_sync_determinism PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_sync_determinism PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_TEST_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/tests/launch")
add_dependencies(test_sync_determinism fusion)
fusion_warnings(test_sync_determinism)
gtest_discover_tests(test_sync_determinism DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration
                     TIMEOUT 180)

# The federated vehicle end to end: accuracy of the default vehicle, a local filter killed.
add_executable(test_federated test_federated.cpp)
target_link_libraries(test_federated PRIVATE GTest::gtest_main)
target_include_directories(test_federated PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_federated PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_federated fusion)
fusion_warnings(test_federated)
gtest_discover_tests(test_federated DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 180
                     RESOURCE_LOCK fusion_dds_processes)

# Monte Carlo through the components: the default vehicle over 20 seeds, no-reset and
# fusion-reset, each seed on offset clocks and on one grid (about 4 min each).
add_executable(test_federated_mc test_federated_mc.cpp)
target_link_libraries(test_federated_mc PRIVATE fusion::estimation GTest::gtest_main)
target_include_directories(test_federated_mc PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_federated_mc PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_federated_mc fusion)
fusion_warnings(test_federated_mc)
gtest_discover_tests(test_federated_mc DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration
                     TIMEOUT 1500)

# fusion calibrate / allan: calibration files the drivers read, bad manoeuvres refused.
add_executable(test_calibrate_cli test_calibrate_cli.cpp)
target_link_libraries(test_calibrate_cli PRIVATE fusion::sensors GTest::gtest_main)
target_include_directories(test_calibrate_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_calibrate_cli PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>")
add_dependencies(test_calibrate_cli fusion)
fusion_warnings(test_calibrate_cli)
gtest_discover_tests(test_calibrate_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration
                     TIMEOUT 180)

# fusion report: the plots of a recorded run exist and are images (needs gnuplot-nox).
add_executable(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE GTest::gtest_main)
target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_report PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_report fusion)
fusion_warnings(test_report)
gtest_discover_tests(test_report DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 180)

# The time contract end to end: offset clocks, byte-identical runs in one and four processes in
# both modes, and runs that produce nothing end with exit code 3 (about 2 min per mode).
add_executable(test_time_contract test_time_contract.cpp)
target_link_libraries(test_time_contract PRIVATE GTest::gtest_main)
target_include_directories(test_time_contract PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_time_contract PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                           FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_time_contract fusion)
fusion_warnings(test_time_contract)
gtest_discover_tests(test_time_contract DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration
                     TIMEOUT 900)
