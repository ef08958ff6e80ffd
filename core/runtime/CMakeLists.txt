# fusion::runtime — the only library that touches Fast DDS and yaml-cpp: participant, typed
# publish/subscribe, component base and registry, strands, timers, clocks, launch files, nodes.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS-Security checks (security.cpp); Fast DDS needs it anyway

fusion_library(
  NAME runtime
  SOURCES src/log.cpp src/clock.cpp src/strand.cpp src/timer.cpp src/schema.cpp
          src/participant.cpp src/wire_types.cpp src/wire_print_ros2.cpp src/launch.cpp src/node.cpp
          src/supervisor.cpp src/security.cpp src/thread_id_cache.cpp src/domain.cpp
  PUBLIC_DEPS fusion::msgs
  PRIVATE_DEPS fastrtps yaml-cpp OpenSSL::Crypto ${CMAKE_DL_LIBS})
