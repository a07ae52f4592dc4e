# Blocking stream client used by hoi-rig, hoi-sub and the integration tests.
add_library(hoi_stream_client stream_client.cpp)
add_library(hoi::stream_client ALIAS hoi_stream_client)
target_link_libraries(hoi_stream_client PUBLIC hoi::protocol PRIVATE Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads hoi_warnings)
