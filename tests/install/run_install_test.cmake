# Installs the build tree into a fresh prefix, then configures, builds and runs the consumer
# project against it. Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, MARCH (the -march the build
# resolved, empty for none).
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)

# The exported targets name the resolved level, never "native" (which each consumer's machine
# would evaluate for itself).
file(GLOB targets ${WORK_DIR}/prefix/lib*/cmake/fusion/fusionTargets*.cmake)
set(exported "")
foreach(f ${targets})
  file(READ ${f} text)
  string(APPEND exported "${text}")
endforeach()
if(exported MATCHES "-march=native")
  message(FATAL_ERROR "the installed targets export -march=native")
endif()
if(MARCH AND NOT exported MATCHES "-march=${MARCH}")
  message(FATAL_ERROR "the installed targets do not export -march=${MARCH}")
endif()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)

# A consumer that compiles for another vector width is refused at configure time, and the
# message names both -march values.
if(MARCH)
  set(other x86-64-v2)
  if(MARCH STREQUAL "x86-64-v2")
    set(other x86-64)
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer
                          -B ${WORK_DIR}/build-other -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
                          -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS=-march=${other}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "a consumer compiling for -march=${other} was accepted by a fusion built "
                        "for -march=${MARCH}")
  endif()
  string(REGEX REPLACE "[ \t\n]+" " " said "${out}${err}")  # CMake wraps the message
  if(NOT said MATCHES "built for -march=${MARCH}, and this project compiles for -march=${other}")
    message(FATAL_ERROR "the refusal does not name both -march values:\n${out}\n${err}")
  endif()
  message(STATUS "refused as expected: -march=${other} against -march=${MARCH}")
endif()
