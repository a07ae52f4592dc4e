add_library(hoi_body skeleton.cpp bvh.cpp asf_amc.cpp joint_map.cpp humanoid.cpp mass_model.cpp
  object_track.cpp)
add_library(hoi::body ALIAS hoi_body)
target_link_libraries(hoi_body PUBLIC hoi::common PRIVATE hoi_warnings)
