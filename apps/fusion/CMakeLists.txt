# The `fusion` command line: one file per command under commands/ (CLI11: each option declared
# once, the help generated from the declarations). Its run-folder tools (evaluate, report,
# smooth, calibrate) are the library fusion_tools, which returns structs: the CLI prints them,
# the integration tests assert on them.
add_library(fusion_tools STATIC evaluate.cpp evaluate_local_reference.cpp evaluate_attitude.cpp
            evaluate_fixes.cpp calibrate.cpp allan.cpp timing.cpp parameter_file.cpp report.cpp
            smooth.cpp convert.cpp)
target_include_directories(fusion_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusion_tools PUBLIC fusion::runtime fusion::runlog fusion::sensorlog fusion::nav
                                          fusion::sensors fusion::estimation fusion::mcap
                                          fusion_component_common)
fusion_warnings(fusion_tools)

find_package(CLI11 REQUIRED CONFIG)  # Debian: libcli11-dev
find_package(fmt REQUIRED CONFIG)    # Debian: libfmt-dev

get_property(components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(
  fusion
  main.cpp
  commands/options.cpp
  commands/launch.cpp
  commands/check.cpp
  commands/components.cpp
  commands/security.cpp
  commands/topics.cpp
  commands/echo.cpp
  commands/evaluate.cpp
  commands/calibrate.cpp
  commands/allan.cpp
  commands/timing.cpp
  commands/report.cpp
  commands/smooth.cpp
  commands/mcap.cpp
  commands/convert.cpp)
target_link_libraries(fusion PRIVATE fusion_tools fusion::mcap CLI11::CLI11 fmt::fmt ${components})
fusion_warnings(fusion)
install(TARGETS fusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
