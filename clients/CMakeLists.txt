add_subdirectory(hoi_retarget)
add_subdirectory(stream)
add_subdirectory(hoi_rig)
add_subdirectory(hoi_sub)
