hoi_add_test(hoi_retarget_cli_test SOURCES hoi_retarget_cli_test.cpp LIBS hoi::body)
target_include_directories(hoi_retarget_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hoi_retarget_cli_test PRIVATE
  HOI_RETARGET_BIN="$<TARGET_FILE:hoi-retarget>" HOI_PREPROCESS_BIN="$<TARGET_FILE:hoi-preprocess>")
add_dependencies(hoi_retarget_cli_test hoi-retarget hoi-preprocess)

hoi_add_test(hoi_retarget_metrics_test SOURCES metrics_test.cpp LIBS hoi_retarget_metrics hoi::assets)
