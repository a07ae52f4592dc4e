# The collecting YAML reader of every input file (room.yaml, pair specs, landmark files).
add_library(hoi_yaml yaml_reader.cpp)
add_library(hoi::yaml ALIAS hoi_yaml)
target_link_libraries(hoi_yaml PUBLIC yaml-cpp hoi::common PRIVATE hoi_warnings)
