add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(assets)
add_subdirectory(map)
