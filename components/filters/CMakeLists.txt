fusion_component(filters ins_filter.cpp integration_filter.cpp nav_state.cpp)
