add_subdirectory(estimation)
add_subdirectory(nav)
