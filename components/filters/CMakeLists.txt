fusion_component(filters ins_filter.cpp)
