# fusion::runtime — the only library that touches Fast DDS and yaml-cpp: participant, typed
# publish/subscribe, component base and registry, strands, timers, clocks, launch files, nodes.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS-Security checks (security.cpp); Fast DDS needs it anyway

# The project's IDL as a schema text (wire_schema.cpp): regenerated when the IDL changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/fusion_msgs.idl)
file(READ ${PROJECT_SOURCE_DIR}/idl/fusion_msgs.idl FUSION_MSGS_IDL)
configure_file(src/fusion_msgs_idl.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/fusion_msgs_idl.cpp @ONLY)

fusion_library(
  NAME runtime
  SOURCES src/log.cpp src/clock.cpp src/strand.cpp src/timer.cpp src/schema.cpp
          src/participant.cpp src/participant_transport.cpp src/participant_endpoints.cpp
          src/wire_types.cpp src/wire_print_ros2.cpp
          src/launch.cpp src/launch_yaml.cpp src/launch_fields.cpp src/launch_sections.cpp
          src/launch_components.cpp src/launch_nodes.cpp src/launch_graph.cpp src/node.cpp
          src/component.cpp
          src/supervisor.cpp src/security.cpp src/thread_id_cache.cpp src/domain.cpp
          src/wire_schema.cpp ${CMAKE_CURRENT_BINARY_DIR}/fusion_msgs_idl.cpp
  PUBLIC_DEPS fusion::msgs
  PRIVATE_DEPS fastrtps yaml-cpp OpenSSL::Crypto ${CMAKE_DL_LIBS})
