fusion_component(synchronizer synchronizer.cpp)
