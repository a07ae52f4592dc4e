hoi_add_test(core_body_test SOURCES skeleton_test.cpp bvh_test.cpp asf_amc_test.cpp joint_map_test.cpp
  humanoid_test.cpp object_track_test.cpp
  LIBS hoi::body hoi::assets)
target_include_directories(core_body_test PRIVATE ${PROJECT_SOURCE_DIR})
