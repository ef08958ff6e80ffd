# Several components over real DDS on loopback, in separate processes started by `fusion launch`.
# One function for every integration test: a GoogleTest program that runs the `fusion` CLI
# (FUSION_CLI), with the project's sources (FUSION_SOURCE_DIR) and test launch files
# (FUSION_TEST_LAUNCH_DIR) at hand.
#   fusion_integration_test(NAME TIMEOUT S [LOCK] [COST C] [LIBS lib...])
# LOCK: never concurrently with the other LOCK tests (they SIGKILL nodes and check /dev/shm for
# segments nobody owns, a machine-wide check). COST: CTest starts costlier tests first (the long
# Monte Carlos, so that they do not run last and alone).
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
function(fusion_integration_test name)
  cmake_parse_arguments(T "LOCK" "TIMEOUT;COST" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} fusion_tools GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                             FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             FUSION_TEST_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/tests/launch")
  add_dependencies(${name} fusion)
  fusion_warnings(${name})
  # These programs drive `fusion` processes and read their output: compiled at -O1 (a third less
  # compile time than -O3, CI's build), the code they test is in the libraries and `fusion`.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  set(props LABELS integration TIMEOUT ${T_TIMEOUT})
  if(T_COST)
    list(APPEND props COST ${T_COST})
  endif()
  if(T_LOCK)
    list(APPEND props RESOURCE_LOCK fusion_dds_processes)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

# fusion launch: nodes as processes, SIGTERM, SIGKILL, respawn, the CLI.
fusion_integration_test(test_launch_processes TIMEOUT 120 LOCK
                        LIBS fusion::runtime ${fusion_components})
# sim -> synchronizer -> recorder, byte-identical in one process, two processes and at 10x.
fusion_integration_test(test_sync_determinism TIMEOUT 180)
# The federated vehicle end to end: accuracy of the default vehicle, a local filter killed.
fusion_integration_test(test_federated TIMEOUT 180 LOCK)
# Monte Carlo through the components: the default vehicle over 20 seeds, no-reset and
# fusion-reset, each seed on offset clocks and on one grid (about 4 min each).
fusion_integration_test(test_federated_mc TIMEOUT 1500 COST 20000 LIBS fusion::estimation)
# The command line: typed options, bad ones refused with the option named (exit 2), help.
fusion_integration_test(test_cli TIMEOUT 120)
# The u-blox decoder against Debian's RTKLIB (convbin, run here) on real receiver logs.
fusion_integration_test(test_receiver_rtklib TIMEOUT 120 LIBS fusion::gnss)
# A receiver on a serial port (a pseudo-terminal), unplugged and plugged in again.
fusion_integration_test(test_receiver_live TIMEOUT 180 LIBS util)
# fusion calibrate / allan: calibration files the drivers read, bad manoeuvres refused.
fusion_integration_test(test_calibrate_cli TIMEOUT 180 LIBS fusion::sensors)
# fusion report: the plots of a recorded run exist and are images (needs gnuplot-nox).
fusion_integration_test(test_report TIMEOUT 180)
# The time contract end to end: offset clocks, byte-identical runs in one and four processes in
# both modes, and runs that produce nothing end with exit code 3 (about 3 min per mode).
fusion_integration_test(test_time_contract TIMEOUT 900 COST 3000)
# nav_now end to end: as good as the master at IMU rate, byte-identical in replay, across four
# processes at 5x real time, and loud when no fused estimate comes.
fusion_integration_test(test_nav_now TIMEOUT 300)
# ReaderFlow on a real domain: a reliable reader pauses losslessly, a best-effort one drops and
# counts.
fusion_integration_test(test_reader_flow TIMEOUT 60 LIBS fusion::runtime)
# In-process delivery: readers of the writer's own participant are handed each sample without
# DDS, readers elsewhere get it through DDS, each exactly once; late readers get the history.
fusion_integration_test(test_in_process TIMEOUT 60 LIBS fusion::runtime)
# The locators a participant announces: shared memory beside loopback UDP when it is on, UDP only
# when it is off.
fusion_integration_test(test_transport TIMEOUT 60 LIBS fusion::runtime)
# Change indication: the default vehicle's estimates on the 60 s clocked drive against the
# committed golden (tests/data/golden_default_vehicle), within stated tolerances.
fusion_integration_test(test_golden_replay TIMEOUT 300)
# fusion evaluate --reference on a synthetic run: every printed figure against its closed form.
fusion_integration_test(test_evaluate_reference TIMEOUT 60 LIBS fusion::nav)
# Raw GNSS: a simulated constellation, tightly against loosely coupled ins_filters.
fusion_integration_test(test_gnss_raw TIMEOUT 240)
# Monte Carlo of the air vehicle (launch_configs/multicopter.yaml): 6 seeds, no NHC, offset
# clocks (about 2.5 min).
fusion_integration_test(test_multicopter_mc TIMEOUT 900 COST 3000 LIBS fusion::estimation)
# DDS-Security: init, check on broken credentials, outsiders and unpermitted insiders on a
# running secured vehicle, estimates identical to the unsecured vehicle's.
find_package(OpenSSL REQUIRED)
fusion_integration_test(test_security TIMEOUT 300 LIBS fusion::runtime OpenSSL::Crypto)
# Hostile input at scale: 100,000 malformed samples of each sensor type published into a running
# vehicle; refused by reason, no non-finite estimate, accuracy and consistency kept (about 40 s).
fusion_integration_test(test_hostile_samples TIMEOUT 300 LIBS fusion::runtime)
fusion_integration_test(test_stream_time TIMEOUT 400 LIBS fusion::runtime)
fusion_integration_test(test_run_end TIMEOUT 600)
# The walk's u-blox log loosely and tightly coupled on its real raw data, three conditions.
fusion_integration_test(test_walk_tight TIMEOUT 300)
