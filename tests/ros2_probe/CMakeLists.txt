# The ROS 2 probe: a participant built from its own IDL of the ROS 2 messages through fastddsgen
# -typeros2 and plain Fast DDS, no project header or library (probe.cpp says what it does).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(probe_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(probe_idl ${CMAKE_CURRENT_SOURCE_DIR}/ros2_interfaces.idl)
add_custom_command(
  OUTPUT ${probe_gen}/ros2_interfaces.cxx ${probe_gen}/ros2_interfacesPubSubTypes.cxx
         ${probe_gen}/ros2_interfaces.h ${probe_gen}/ros2_interfacesPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${probe_gen}
  COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${probe_gen} ${probe_idl}
  DEPENDS ${probe_idl}
  COMMENT "fastddsgen -typeros2: the probe's own ROS 2 types"
  VERBATIM)
# Generated code: compiled without the project's warnings.
add_library(ros2_probe_types STATIC ${probe_gen}/ros2_interfaces.cxx
                                    ${probe_gen}/ros2_interfacesPubSubTypes.cxx)
target_include_directories(ros2_probe_types SYSTEM PUBLIC ${probe_gen})
target_link_libraries(ros2_probe_types PUBLIC fastcdr fastrtps)
add_executable(ros2_probe probe.cpp)
target_link_libraries(ros2_probe PRIVATE ros2_probe_types)
fusion_warnings(ros2_probe)

# The vehicle fed and read by the probe (run.sh), then the probe's captured payloads decoded by
# Foxglove's ROS 2 decoder (tests/ros2_decode; `scripts/dev test` installs it from its lock file).
set(ros2_captures ${CMAKE_BINARY_DIR}/ros2_captures)
add_test(NAME ros2_probe_vehicle
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:fusion>
                 $<TARGET_FILE:ros2_probe> ${PROJECT_SOURCE_DIR}/tests/launch ${ros2_captures})
set_tests_properties(ros2_probe_vehicle PROPERTIES LABELS integration TIMEOUT 300
                                                   FIXTURES_SETUP ros2_captures)
find_program(NODE node)
add_test(NAME ros2_decode_foxglove
         COMMAND ${NODE} ${PROJECT_SOURCE_DIR}/tests/ros2_decode/decode.mjs ${ros2_captures})
set_tests_properties(ros2_decode_foxglove PROPERTIES LABELS integration TIMEOUT 60
                                                     FIXTURES_REQUIRED ros2_captures)
