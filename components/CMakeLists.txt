# One folder per component type; each is one OBJECT library with one registration, linked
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
add_subdirectory(sensor_drivers)
add_subdirectory(synchronizer)
add_subdirectory(recorder)
add_subdirectory(filters)
add_subdirectory(compass)
add_subdirectory(ahrs)
add_subdirectory(nav_now)
