fusion_component(example_ticker ticker.cpp)
