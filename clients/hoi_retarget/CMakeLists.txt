# hoi-retarget: the online stage without the network. Links no TetGen.
# The motion-quality figures are a library of their own so that tests/clients can unit-test them.
add_library(hoi_retarget_quality STATIC motion_quality.cpp)
target_include_directories(hoi_retarget_quality PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hoi_retarget_quality PUBLIC hoi::retarget hoi::body hoi::geometry PRIVATE hoi::proto hoi_warnings)
add_executable(hoi-retarget main.cpp)
target_include_directories(hoi-retarget PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hoi-retarget PRIVATE hoi_retarget_quality hoi::retarget hoi::body hoi::map hoi::protocol CLI11::CLI11 hoi_warnings)
install(TARGETS hoi-retarget)
