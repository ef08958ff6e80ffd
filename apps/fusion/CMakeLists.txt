# The `fusion` command line: launch, check, components, topics, echo, evaluate, calibrate, allan.
# Its run-folder tools (evaluate, report, smooth, calibrate) are the library fusion_tools, which
# returns structs: the CLI prints them, the integration tests assert on them.
add_library(fusion_tools STATIC evaluate.cpp calibrate.cpp report.cpp smooth.cpp)
target_include_directories(fusion_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusion_tools PUBLIC fusion::runtime fusion::runlog fusion::sensorlog fusion::nav
                                          fusion::sensors fusion::estimation)
fusion_warnings(fusion_tools)

get_property(components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(fusion main.cpp)
target_link_libraries(fusion PRIVATE fusion_tools ${components})
fusion_warnings(fusion)
install(TARGETS fusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
