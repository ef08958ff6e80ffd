# Unit tests of core/: closed forms, properties, golden data, bad input.
find_package(nlohmann_json 3 REQUIRED)
function(fusion_unit_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE fusion::estimation fusion::nav fusion::time
                                        fusion::sensorlog fusion::runlog fusion::sensors fusion::sim
                                        fusion::gnss fusion::ins fusion::mcap fusion::live nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE FUSION_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  fusion_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)
endfunction()

foreach(t test_estimate_fusion test_least_squares test_kalman test_kf_robot_golden
          test_steady_state test_digital_filters test_consistency test_rotation test_wgs84
          test_compass test_time test_sensorlog test_sensors test_sim test_ins_ekf test_federated_fusion
          test_calibration test_ins_timeline test_federated_master test_output_predictor
          test_alignment test_gnss test_tight_coupling test_ahrs test_sample_check
          test_gnss_timing test_motion_history test_runlog test_aiding_checks test_local_filter
          test_ros_frames test_mcap test_live test_ubx test_nmea test_rtcm3)
  fusion_unit_test(${t})
endforeach()

# Runtime unit tests (no DDS traffic): strand, timers, schema, launch-file validation, the
# thread-id cache.
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
foreach(t test_runtime_core test_launch_validation test_thread_id_cache test_ros2_wire)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE fusion::runtime ${fusion_components} GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  fusion_warnings(${t})
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)
endforeach()
target_include_directories(test_thread_id_cache PRIVATE ${PROJECT_SOURCE_DIR}/core/runtime/src)
