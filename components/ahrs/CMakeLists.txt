fusion_component(ahrs ahrs.cpp)
