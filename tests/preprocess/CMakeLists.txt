hoi_add_test(preprocess_test
  SOURCES harmonic_map_test.cpp untangle_test.cpp interaction_space_test.cpp build_map_test.cpp
          mesh_io_test.cpp tetgen_mesher_test.cpp scene_import_test.cpp clean_test.cpp correspond_test.cpp
          rigid_icp_test.cpp pair_spec_test.cpp revolution_warp_test.cpp report_test.cpp genus0_surface_test.cpp object_regions_test.cpp
          distance_field_test.cpp
  LIBS hoi::preprocess hoi::assets hoi::map hoi::proto hoi_tetgen_mesher GTest::gmock)
target_include_directories(preprocess_test PRIVATE ${PROJECT_SOURCE_DIR})

# The CLI end to end: real binary, real files, bad input.
add_test(NAME preprocess_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:hoi-preprocess>)
set_tests_properties(preprocess_cli PROPERTIES TIMEOUT 300)

# `pair` end to end on template chairs: the example spec, progress JSON, report, bad specs.
add_test(NAME preprocess_pair_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_cli_test.sh $<TARGET_FILE:hoi-preprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(preprocess_pair_cli PROPERTIES TIMEOUT 400)
if(HOI_SANITIZE_ADDRESS OR HOI_SANITIZE_THREAD)
  set_tests_properties(preprocess_pair_cli PROPERTIES ENVIRONMENT HOI_PAIR_TEST_QUICK=1 TIMEOUT 1200)
endif()

# `pair` on the real objects of ../shared/data (skipped when absent), in three groups so that
# none runs much over a few minutes (3-5 on this machine); the figures go to the test log. Optimised builds only: a
# group takes 1.5–3.5 minutes in the release preset, and sanitizer builds at -O0 are several
# times slower, beyond the timeout (the template-chair test above covers the same code there).
if(NOT HOI_SANITIZE_ADDRESS AND NOT HOI_SANITIZE_THREAD)
  foreach(group chairs_a chairs_b chairs_c)
    add_test(NAME preprocess_pair_real_${group}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_real_test.sh $<TARGET_FILE:hoi-preprocess>
              ${PROJECT_SOURCE_DIR}/../shared/data ${group})
    set_tests_properties(preprocess_pair_real_${group} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
  endforeach()
endif()

# `clean` on every real object of ../shared/data (skipped when absent): one genus-0 surface
# each, 95% of the raw surface within 1 cm, at most 2 cm larger on any axis.
if(NOT HOI_SANITIZE_ADDRESS AND NOT HOI_SANITIZE_THREAD)
  add_test(NAME preprocess_clean_real
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clean_real_test.sh $<TARGET_FILE:hoi-preprocess> ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(preprocess_clean_real PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
