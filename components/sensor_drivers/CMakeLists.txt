fusion_component(sensor_drivers driver.cpp imu.cpp magnetometer.cpp gnss.cpp)
