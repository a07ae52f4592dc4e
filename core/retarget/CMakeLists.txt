add_library(hoi_retarget pair_model.cpp posture.cpp preset.cpp retargeter.cpp)
add_library(hoi::retarget ALIAS hoi_retarget)
target_link_libraries(hoi_retarget PUBLIC hoi::body hoi::map hoi::geometry PRIVATE hoi_warnings)
