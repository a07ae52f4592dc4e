# Generated protobuf code: a leaf library. Warnings of generated code are not ours to fix.
add_library(hoi_proto hoi/v1/map.proto hoi/v1/stream.proto hoi/v1/admin.proto hoi/v1/preprocess.proto hoi/v1/web.proto
  hoi/v1/retarget.proto hoi/v1/subscriber.proto
  json_text.cpp)
add_library(hoi::proto ALIAS hoi_proto)
protobuf_generate(TARGET hoi_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(hoi_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(hoi_proto PUBLIC protobuf::libprotobuf)
