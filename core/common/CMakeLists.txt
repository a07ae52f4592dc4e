add_library(hoi_common status.cpp check.cpp sha256.cpp utf8.cpp)
add_library(hoi::common ALIAS hoi_common)
target_include_directories(hoi_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hoi_common PUBLIC Eigen3::Eigen PRIVATE OpenSSL::Crypto hoi_warnings)
