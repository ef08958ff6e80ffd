# FUSION_MARCH=native (the default) on each architecture: on x86-64 it resolves to this CPU's
# level, by name; for a compiler that targets aarch64 (a wrapper around this one that reports
# aarch64's macros instead of x86-64's) it must configure, with no -march, not stop.
#   cmake -DCXX=<compiler> -DSOURCE_DIR=<project> -DWORK_DIR=<dir> -P test_march.cmake
include(${SOURCE_DIR}/cmake/FusionMarch.cmake)
set(FUSION_MARCH native)

set(CMAKE_CXX_COMPILER ${CXX})
fusion_resolve_march()
execute_process(COMMAND ${CXX} -dM -E -x c++ /dev/null OUTPUT_VARIABLE host_macros)
if(host_macros MATCHES "#define __x86_64__ ")
  if(NOT FUSION_MARCH_RESOLVED MATCHES "^x86-64(-v[234])?$")
    message(FATAL_ERROR "x86-64: native resolved to '${FUSION_MARCH_RESOLVED}', not a level")
  endif()
endif()

file(MAKE_DIRECTORY ${WORK_DIR})
set(fake ${WORK_DIR}/aarch64-cxx)
file(WRITE ${fake} "#!/bin/sh\n'${CXX}' \"$@\" | grep -v '__x86_64__\\|__amd64__'\n"
                   "echo '#define __aarch64__ 1'\n")
file(CHMOD ${fake} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
set(CMAKE_CXX_COMPILER ${fake})
set(FUSION_MARCH_RESOLVED unset)
fusion_resolve_march()
if(NOT FUSION_MARCH_RESOLVED STREQUAL "")
  message(FATAL_ERROR "aarch64: native resolved to '${FUSION_MARCH_RESOLVED}', expected none")
endif()
message(STATUS "FUSION_MARCH=native: x86-64 and aarch64 resolved as expected")
