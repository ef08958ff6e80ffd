# Small programs, each teaching one idea of the seed lecture with the libraries. Each prints its
# results and exits non-zero when its own check fails; CTest runs them all (label "example"), and
# `scripts/dev run` runs them as the main job until the default vehicle exists.
set(FUSION_EXAMPLES example_two_sensor_fusion example_gyro_line_fit example_gnss_position
                    example_tilt_compass)
foreach(ex ${FUSION_EXAMPLES})
  add_executable(${ex} ${ex}.cpp)
  target_link_libraries(${ex} PRIVATE fusion::estimation fusion::nav)
  fusion_warnings(${ex})
  if(FUSION_BUILD_TESTS)
    add_test(NAME ${ex} COMMAND ${ex})
    set_tests_properties(${ex} PROPERTIES LABELS example TIMEOUT 60)
  endif()
endforeach()
