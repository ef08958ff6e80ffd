# What several component types share (one library, linked by each): NavState <-> INS estimate,
# the IMU noise parameters of an INS.
add_library(fusion_component_common STATIC nav_state.cpp imu_noise.cpp)
target_link_libraries(fusion_component_common PUBLIC fusion::runtime fusion::nav)
fusion_warnings(fusion_component_common)
