fusion_component(gnss gnss.cpp gnss_receiver.cpp gnss_ros.cpp gnss_spec.cpp gnss_convert.cpp)
target_link_libraries(fusion_component_gnss PUBLIC fusion_component_driver)
target_link_libraries(fusion_component_gnss PUBLIC fusion::gnss)
