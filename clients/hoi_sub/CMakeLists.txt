add_executable(hoi-sub main.cpp)
target_link_libraries(hoi-sub PRIVATE hoi::stream_client hoi::protocol hoi::proto hoi::body CLI11::CLI11 hoi_warnings)
