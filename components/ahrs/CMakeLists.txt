fusion_component(ahrs ahrs.cpp ahrs_spec.cpp)
target_link_libraries(fusion_component_ahrs PUBLIC fusion::nav)
