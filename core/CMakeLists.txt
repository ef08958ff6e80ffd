add_subdirectory(estimation)
add_subdirectory(nav)
add_subdirectory(runtime)
add_subdirectory(time)
