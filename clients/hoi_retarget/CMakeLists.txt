# hoi-retarget: the online stage without the network. Links no TetGen.
add_executable(hoi-retarget main.cpp metrics.cpp)
target_include_directories(hoi-retarget PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hoi-retarget PRIVATE hoi::retarget hoi::body hoi::map hoi::protocol CLI11::CLI11 hoi_warnings)
install(TARGETS hoi-retarget)
