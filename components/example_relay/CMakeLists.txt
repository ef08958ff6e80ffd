fusion_component(example_relay relay.cpp)
