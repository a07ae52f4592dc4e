add_executable(hoi-rig main.cpp)
target_link_libraries(hoi-rig PRIVATE hoi::stream_client hoi::protocol hoi::body Boost::headers CLI11::CLI11
  Threads::Threads hoi_warnings)
