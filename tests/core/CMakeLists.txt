# Core tests are added here (one binary per folder of core/).
hoi_add_test(core_common_test
  SOURCES common/status_test.cpp common/check_test.cpp common/sha256_test.cpp
          common/conventions_test.cpp common/utf8_test.cpp
  LIBS hoi::common)

hoi_add_test(core_geometry_test
  SOURCES geometry/tri_mesh_test.cpp geometry/tet_mesh_test.cpp geometry/aabb_tree_test.cpp
          geometry/tet_locator_test.cpp geometry/winding_number_test.cpp
          geometry/self_intersection_test.cpp geometry/closest_point_test.cpp geometry/polygon_2d_test.cpp
          geometry/fast_winding_number_test.cpp geometry/distance_grid_test.cpp
  LIBS hoi::geometry hoi::assets GTest::gmock)

hoi_add_test(core_assets_test
  SOURCES assets/bike_template_test.cpp assets/chair_template_test.cpp assets/glass_template_test.cpp
    assets/ride_motion_test.cpp
  LIBS hoi::assets GTest::gmock)

# map_file_test builds and edits raw hoi.v1 payloads, so it needs the generated protobuf code.
hoi_add_test(core_map_test
  SOURCES map/map_data_test.cpp map/map_file_test.cpp map/spatial_map_test.cpp
          allocation_counter.cpp
  LIBS hoi::map hoi::proto GTest::gmock Threads::Threads)
