fusion_component(recorder recorder.cpp recorder_spec.cpp recorder_rows.cpp recorder_sim.cpp)
target_link_libraries(fusion_component_recorder PUBLIC fusion::scenario fusion::runlog fusion::estimation)
