# The `fusion` command line: launch, check, components, topics, echo.
get_property(components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(fusion main.cpp)
target_link_libraries(fusion PRIVATE fusion::runtime ${components})
fusion_warnings(fusion)
install(TARGETS fusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
