# Resolves FUSION_MARCH to the -march value every project target is compiled with and that the
# installed package exports to its consumers.
#
# "native" means "whatever CPU configured this build": exported literally, it would be
# re-evaluated on each consumer's machine, so a consumer on another CPU would compile its Eigen
# code for another vector width than the installed libraries (Eigen's alignment of fixed-size
# objects then differs across translation units) and the libraries could stop with SIGILL there.
# So "native" is resolved here, once, to the x86-64 micro-architecture level (x86-64, -v2, -v3,
# -v4) of the configuring CPU: the libraries are built for that level and the package exports
# it by name. fusionConfig.cmake refuses a consumer that compiles for another -march or whose
# CPU lacks that level (cmake/fusionConfig.cmake.in). On another architecture (ARM) "native"
# means the compiler's default target: no -march, nothing exported.
#
# Sets FUSION_MARCH_RESOLVED (empty: the compiler's default, no -march flag).
function(fusion_resolve_march)
  set(requested "${FUSION_MARCH}")
  if(NOT requested STREQUAL "native")
    set(FUSION_MARCH_RESOLVED "${requested}" PARENT_SCOPE)
    if(requested)
      message(STATUS "fusion: -march=${requested} (FUSION_MARCH)")
    else()
      message(STATUS "fusion: the compiler's default -march (FUSION_MARCH empty)")
    endif()
    return()
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native -dM -E -x c++ /dev/null
                  RESULT_VARIABLE rc OUTPUT_VARIABLE macros ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "fusion: FUSION_MARCH=native, but ${CMAKE_CXX_COMPILER} -march=native "
                        "failed (${rc}): ${err}\nSet FUSION_MARCH to a named level (e.g. "
                        "-DFUSION_MARCH=x86-64-v3) or empty for the compiler's default.")
  endif()
  if(NOT macros MATCHES "#define __x86_64__ ")
    # Another architecture (ARM: a Jetson, a Raspberry Pi, a flight computer): its CPUs have no
    # agreed levels to resolve "native" to, so the default builds for the compiler's default
    # target (aarch64: armv8-a with NEON, which Eigen vectorizes), portable to every CPU of the
    # architecture, and exports no -march. A fleet of one CPU names it.
    set(arch "this architecture")
    if(macros MATCHES "#define __aarch64__ ")
      set(arch "aarch64")
    elseif(macros MATCHES "#define __arm__ ")
      set(arch "32-bit ARM")
    endif()
    message(STATUS "fusion: FUSION_MARCH=native resolves only on x86-64; on ${arch} it builds "
                   "for the compiler's default target, portable, with no -march exported. For "
                   "one CPU, name its level (e.g. -DFUSION_MARCH=armv8.2-a for a Jetson Xavier "
                   "or a Raspberry Pi 5).")
    set(FUSION_MARCH_RESOLVED "" PARENT_SCOPE)
    return()
  endif()
  # The features that define each level (x86-64 psABI, "micro-architecture levels"; CMPXCHG16B
  # shows as __GCC_HAVE_SYNC_COMPARE_AND_SWAP_16).
  set(v2 __GCC_HAVE_SYNC_COMPARE_AND_SWAP_16 __LAHF_SAHF__ __POPCNT__ __SSE3__ __SSE4_1__ __SSE4_2__ __SSSE3__)
  set(v3 __AVX__ __AVX2__ __BMI__ __BMI2__ __F16C__ __FMA__ __LZCNT__ __MOVBE__ __XSAVE__)
  set(v4 __AVX512F__ __AVX512BW__ __AVX512CD__ __AVX512DQ__ __AVX512VL__)
  set(level "x86-64")
  foreach(candidate v2 v3 v4)
    foreach(feature ${${candidate}})
      if(NOT macros MATCHES "#define ${feature} ")
        set(missing ${feature})
        break()
      endif()
    endforeach()
    if(missing)
      break()
    endif()
    set(level "x86-64-${candidate}")
  endforeach()
  message(STATUS "fusion: FUSION_MARCH=native is ${level} on this CPU: built and exported as "
                 "-march=${level}")
  set(FUSION_MARCH_RESOLVED "${level}" PARENT_SCOPE)
endfunction()
