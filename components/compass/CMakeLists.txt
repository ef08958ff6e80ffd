fusion_component(compass compass.cpp)
