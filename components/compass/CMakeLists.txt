fusion_component(compass compass.cpp)
target_link_libraries(fusion_component_compass PUBLIC fusion::nav fusion::sensors)
