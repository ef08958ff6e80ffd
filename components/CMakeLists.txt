# One folder per component type, named as the type; each is one OBJECT library
# (fusion_component_<type>) with one registration and its README, linked
# whole into the programs that host components (the `fusion` CLI, tests), so the registration
# object is never dropped by the linker.
set_property(GLOBAL PROPERTY FUSION_COMPONENTS "")
function(fusion_component name)
  set(target fusion_component_${name})
  add_library(${target} OBJECT ${ARGN})
  target_link_libraries(${target} PUBLIC fusion::runtime fusion::sensorlog fusion::time)
  fusion_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY FUSION_COMPONENTS ${target})
endfunction()

add_subdirectory(common)
add_subdirectory(example_ticker)
add_subdirectory(example_relay)
add_subdirectory(imu)
add_subdirectory(magnetometer)
add_subdirectory(gnss)
add_subdirectory(synchronizer)
add_subdirectory(recorder)
add_subdirectory(ins_filter)
add_subdirectory(integration_filter)
add_subdirectory(compass)
add_subdirectory(ahrs)
add_subdirectory(nav_now)
add_subdirectory(ros2_bridge)
add_subdirectory(ros2_sensor_out)
add_subdirectory(live_view)
