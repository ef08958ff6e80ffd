# Helpers shared by every project target.

# Warnings are errors in project code (never in generated or third-party code), unless
# FUSION_WERROR is off (a consumer building with another compiler than CI's).
function(fusion_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra $<$<BOOL:${FUSION_WERROR}>:-Werror>
                                           -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wpedantic)
  # GCC 12 reports -W(maybe-)uninitialized inside its own AVX-512 intrinsic headers (the
  # deliberate `__m512d __Y = __Y;` of _mm512_undefined_pd) whenever Eigen vectorizes with
  # AVX-512: GCC bug 105593, fixed in GCC 13. Only those diagnostics, only there; a portable
  # build (-DFUSION_MARCH=) keeps them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13
     AND FUSION_MARCH_RESOLVED)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endfunction()

# fusion_library(NAME <short> SOURCES ... DEPS ...)
# Creates target fusion_<short>, alias fusion::<short>, exported as fusion::<short>, with headers
# under <dir>/include installed to include/.
function(fusion_library)
  cmake_parse_arguments(FL "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target fusion_${FL_NAME})
  if(NOT FL_SOURCES)  # header-only
    add_library(${target} INTERFACE)
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${FL_NAME})
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(${target} INTERFACE cxx_std_17)
    target_link_libraries(${target} INTERFACE ${FL_PUBLIC_DEPS})
    if(FUSION_MARCH_RESOLVED)
      target_compile_options(${target} INTERFACE -march=${FUSION_MARCH_RESOLVED})
    endif()
  else()
    add_library(${target} ${FL_SOURCES})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${FL_NAME} OUTPUT_NAME fusion_${FL_NAME}
                                               POSITION_INDEPENDENT_CODE ON)
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(${target} PUBLIC cxx_std_17)
    target_link_libraries(${target} PUBLIC ${FL_PUBLIC_DEPS} PRIVATE ${FL_PRIVATE_DEPS})
    if(FUSION_MARCH_RESOLVED)
      target_compile_options(${target} PUBLIC -march=${FUSION_MARCH_RESOLVED})
    endif()
    fusion_warnings(${target})
    if(FUSION_FUZZ AND FL_NAME IN_LIST FUSION_FUZZ_PLAIN)  # not instrumented (CMakeLists.txt)
      target_compile_options(${target} PRIVATE -O1 -g0 -fno-sanitize=all)
    endif()
  endif()
  add_library(fusion::${FL_NAME} ALIAS ${target})
  install(TARGETS ${target} EXPORT fusionTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
