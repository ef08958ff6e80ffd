# fusion::msgs — the wire types, generated from fusion_msgs.idl by fastddsgen at build time.
# The generated code lives in the build tree only and is compiled without the project's
# warnings; its headers are SYSTEM headers for everything that includes them.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(idl ${CMAKE_CURRENT_SOURCE_DIR}/fusion_msgs.idl)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(outputs ${gen}/fusion_msgs.h ${gen}/fusion_msgs.cxx ${gen}/fusion_msgsPubSubTypes.h
            ${gen}/fusion_msgsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -cs -replace -d ${gen} ${idl}
  DEPENDS ${idl}
  COMMENT "fastddsgen: generating the wire types from fusion_msgs.idl"
  VERBATIM)

# The ROS 2 standard messages (ros2_msgs.idl): -typeros2 gives them ROS 2's DDS type names
# (`sensor_msgs::msg::dds_::Imu_`), so a ROS 2 participant matches them.
set(ros2_idl ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msgs.idl)
set(ros2_outputs ${gen}/ros2_msgs.h ${gen}/ros2_msgs.cxx ${gen}/ros2_msgsPubSubTypes.h
                 ${gen}/ros2_msgsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${ros2_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${gen} ${ros2_idl}
  DEPENDS ${ros2_idl}
  COMMENT "fastddsgen -typeros2: generating the ROS 2 wire types from ros2_msgs.idl"
  VERBATIM)

add_library(fusion_msgs ${gen}/fusion_msgs.cxx ${gen}/fusion_msgsPubSubTypes.cxx
                        ${gen}/ros2_msgs.cxx ${gen}/ros2_msgsPubSubTypes.cxx)
add_library(fusion::msgs ALIAS fusion_msgs)
set_target_properties(fusion_msgs PROPERTIES EXPORT_NAME msgs POSITION_INDEPENDENT_CODE ON)
target_include_directories(fusion_msgs SYSTEM PUBLIC $<BUILD_INTERFACE:${gen}>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fusion/msgs>)
target_link_libraries(fusion_msgs PUBLIC fastcdr fastrtps)
install(TARGETS fusion_msgs EXPORT fusionTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${gen}/fusion_msgs.h ${gen}/fusion_msgsPubSubTypes.h ${gen}/ros2_msgs.h
              ${gen}/ros2_msgsPubSubTypes.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fusion/msgs)
