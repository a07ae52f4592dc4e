add_library(hoi_geometry tri_mesh.cpp tet_mesh.cpp aabb_tree.cpp tet_locator.cpp
  winding_number.cpp self_intersection.cpp closest_point.cpp polygon_2d.cpp fast_winding_number.cpp obj_text.cpp
  distance_grid.cpp)
add_library(hoi::geometry ALIAS hoi_geometry)
target_link_libraries(hoi_geometry PUBLIC hoi::common PRIVATE hoi_warnings)
