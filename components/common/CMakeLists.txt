# What several component types share; none of it registers a type.
# fusion_component_common: NavState <-> INS estimate, the IMU noise parameters of an INS
# (ins_filter, integration_filter, nav_now), the ROS 2 message conversions (ros2_convert: the
# drivers' source ros2, ros2_bridge), the sensor-log rows of the wire types (log_rows) and a run
# as an MCAP file (mcap_log: the recorder, `fusion convert`).
add_library(fusion_component_common STATIC nav_state.cpp imu_noise.cpp ros2_convert.cpp log_rows.cpp
                                            mcap_log.cpp ros2_view.cpp)
target_link_libraries(fusion_component_common PUBLIC fusion::runtime fusion::nav fusion::runlog fusion::mcap)
fusion_warnings(fusion_component_common)
# fusion_component_driver: the stream driver base of imu, magnetometer and gnss (sources, pacing,
# progress, bad-input accounting; DRIVERS.md).
add_library(fusion_component_driver STATIC driver.cpp driver_params.cpp driver_vehicle.cpp
                                            mcap_topics.cpp mcap_rows.cpp byte_source.cpp)
target_link_libraries(fusion_component_driver PUBLIC fusion_component_common fusion::runtime fusion::scenario fusion::sensorlog
                                                     fusion::time fusion::sensors fusion::nav fusion::mcap)
fusion_warnings(fusion_component_driver)
