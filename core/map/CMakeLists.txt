add_library(hoi_map map_data.cpp map_file.cpp spatial_map.cpp)
add_library(hoi::map ALIAS hoi_map)
target_link_libraries(hoi_map PUBLIC hoi::geometry PRIVATE hoi::proto hoi_warnings)
