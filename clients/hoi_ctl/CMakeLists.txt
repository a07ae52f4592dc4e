add_executable(hoi-ctl main.cpp)
target_link_libraries(hoi-ctl PRIVATE hoi::proto CLI11::CLI11 Boost::headers hoi_warnings)
