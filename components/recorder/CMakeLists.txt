fusion_component(recorder recorder.cpp)
