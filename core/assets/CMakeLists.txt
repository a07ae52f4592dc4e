add_library(hoi_assets bike_template.cpp chair_template.cpp glass_template.cpp grasp_motion.cpp ride_motion.cpp sit_motion.cpp)
add_library(hoi::assets ALIAS hoi_assets)
target_link_libraries(hoi_assets PUBLIC hoi::geometry hoi::body PRIVATE hoi_warnings)
