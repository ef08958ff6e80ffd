# What several component types share (one library, linked by each): NavState <-> INS estimate.
add_library(fusion_component_common STATIC nav_state.cpp)
target_link_libraries(fusion_component_common PUBLIC fusion::runtime fusion::nav)
fusion_warnings(fusion_component_common)
