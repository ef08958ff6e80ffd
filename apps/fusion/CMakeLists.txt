# The `fusion` command line: launch, check, components, topics, echo, evaluate, calibrate, allan.
get_property(components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(fusion main.cpp evaluate.cpp calibrate.cpp report.cpp smooth.cpp)
target_link_libraries(fusion PRIVATE fusion::runtime fusion::sensorlog fusion::nav fusion::sensors
                                     ${components})
fusion_warnings(fusion)
install(TARGETS fusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
