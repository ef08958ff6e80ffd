fusion_component(recorder recorder.cpp recorder_spec.cpp recorder_sim.cpp)
target_link_libraries(fusion_component_recorder PUBLIC fusion::scenario fusion::runlog fusion::estimation fusion::mcap
                                                         fusion_component_common)
