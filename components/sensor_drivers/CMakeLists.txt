fusion_component(sensor_drivers driver.cpp imu.cpp magnetometer.cpp gnss.cpp)
target_link_libraries(fusion_component_sensor_drivers PUBLIC fusion::gnss)
