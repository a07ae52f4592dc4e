add_library(hoi_retarget balance.cpp contacts.cpp follower.cpp options.cpp pair_model.cpp posture.cpp preset.cpp retargeter.cpp roles.cpp)
add_library(hoi::retarget ALIAS hoi_retarget)
target_link_libraries(hoi_retarget PUBLIC hoi::body hoi::map hoi::geometry PRIVATE hoi_warnings)
