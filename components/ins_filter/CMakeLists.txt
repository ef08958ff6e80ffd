fusion_component(ins_filter ins_filter.cpp ins_filter_spec.cpp ins_filter_config.cpp)
target_link_libraries(fusion_component_ins_filter PUBLIC fusion_component_common fusion::ins
                                                          fusion::runlog)
