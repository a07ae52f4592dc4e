hoi_add_test(hoi_retarget_cli_test SOURCES hoi_retarget_cli_test.cpp LIBS hoi::body)
target_include_directories(hoi_retarget_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hoi_retarget_cli_test PRIVATE
  HOI_RETARGET_BIN="$<TARGET_FILE:hoi-retarget>" HOI_PREPROCESS_BIN="$<TARGET_FILE:hoi-preprocess>")
add_dependencies(hoi_retarget_cli_test hoi-retarget hoi-preprocess)

hoi_add_test(hoi_retarget_quality_test SOURCES motion_quality_test.cpp LIBS hoi_retarget_quality hoi::assets hoi::proto)
# web.viewer: the browser viewer in Debian's headless Chromium (playwright-core from
# clients/web/node_modules) against the real daemon and hoi-rig; screenshots in
# web_artifacts/. Skips (exit 77) without /usr/bin/chromium or node_modules; scripts/setup.sh
# installs both, so it runs in CI.
find_program(HOI_NODE node)
if(HOI_NODE)
  add_test(NAME web.viewer
    COMMAND ${HOI_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_test.mjs
      --serverd $<TARGET_FILE:hoi-serverd> --preprocess $<TARGET_FILE:hoi-preprocess> --rig $<TARGET_FILE:hoi-rig>
      --web-root ${HOI_WEB_OUT} --web-dir ${HOI_WEB_DIR} --artifacts ${CMAKE_CURRENT_BINARY_DIR}/web_artifacts)
  set_tests_properties(web.viewer PROPERTIES TIMEOUT 60 LABELS "web;server" SKIP_RETURN_CODE 77)
  # web.ar: the viewer's AR mode in the same Chromium with IWER (npm iwer, an emulated Quest 3,
  # loaded by the test only): hit-test placement through SetObjectPlacement, the avatar in the
  # XR frame, a daemon restart. Same skip rule.
  add_test(NAME web.ar
    COMMAND ${HOI_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/ar_test.mjs
      --serverd $<TARGET_FILE:hoi-serverd> --preprocess $<TARGET_FILE:hoi-preprocess> --rig $<TARGET_FILE:hoi-rig>
      --web-root ${HOI_WEB_OUT} --web-dir ${HOI_WEB_DIR} --artifacts ${CMAKE_CURRENT_BINARY_DIR}/web_artifacts)
  set_tests_properties(web.ar PROPERTIES TIMEOUT 90 LABELS "web;server" SKIP_RETURN_CODE 77)
else()
  message(STATUS "web.viewer test: node not found; not registered")
endif()
