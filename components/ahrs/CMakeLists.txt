fusion_component(ahrs ahrs.cpp)
target_link_libraries(fusion_component_ahrs PUBLIC fusion::nav)
