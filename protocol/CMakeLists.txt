# The stream protocol's codecs (framing, skeleton and frame conversion, recordings): shared by
# the daemon and the clients.
add_library(hoi_protocol codec.cpp framing.cpp host_port.cpp recording.cpp)
add_library(hoi::protocol ALIAS hoi_protocol)
target_link_libraries(hoi_protocol PUBLIC hoi::proto hoi::body PRIVATE hoi_warnings)
