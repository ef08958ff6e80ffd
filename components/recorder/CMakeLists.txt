fusion_component(recorder recorder.cpp)
target_link_libraries(fusion_component_recorder PUBLIC fusion::scenario fusion::runlog fusion::estimation)
