add_executable(hoi-ctl main.cpp)
target_link_libraries(hoi-ctl PRIVATE hoi::proto hoi::protocol CLI11::CLI11 Boost::headers hoi_warnings)
