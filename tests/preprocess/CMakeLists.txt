hoi_add_test(preprocess_test
  SOURCES harmonic_map_test.cpp untangle_test.cpp interaction_space_test.cpp build_map_test.cpp
          mesh_io_test.cpp tetgen_mesher_test.cpp scene_import_test.cpp offset_surface_test.cpp nonrigid_icp_test.cpp
  LIBS hoi::preprocess hoi::assets hoi::map hoi_tetgen_mesher)
target_include_directories(preprocess_test PRIVATE ${PROJECT_SOURCE_DIR})

# The CLI end to end: real binary, real files, bad input.
add_test(NAME preprocess_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:hoi-preprocess>)
set_tests_properties(preprocess_cli PROPERTIES TIMEOUT 300)
