# The browser viewer (README "Viewer"): vite builds clients/web into server/web of the build
# tree, next to hoi-serverd, which serves that directory at `/` by default (http.web_root
# overrides it). Needs node_modules (scripts/setup.sh runs `npm ci`); without it the viewer is
# not built, the daemon answers `/` with a 404 saying so, and web_viewer_test skips.
find_program(HOI_NPM npm)
set(HOI_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
set(HOI_WEB_OUT ${PROJECT_BINARY_DIR}/server/web CACHE INTERNAL "")
if(HOI_NPM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/vite/package.json)
  file(GLOB hoi_web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
  add_custom_command(OUTPUT ${HOI_WEB_OUT}/index.html
    COMMAND ${HOI_NPM} run --silent build -- --outDir ${HOI_WEB_OUT} --emptyOutDir --logLevel warn
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS ${hoi_web_sources} index.html vite.config.js package.json package-lock.json
            ${PROJECT_SOURCE_DIR}/proto/hoi/v1/stream.proto
    COMMENT "Building the web viewer (vite) into ${HOI_WEB_OUT}"
    VERBATIM)
  add_custom_target(hoi-web ALL DEPENDS ${HOI_WEB_OUT}/index.html)
  set(HOI_WEB_BUILT ON CACHE INTERNAL "")
else()
  message(STATUS "web viewer: not built (no clients/web/node_modules: run scripts/setup.sh)")
  add_custom_target(hoi-web COMMAND ${CMAKE_COMMAND} -E echo
    "web viewer not built: run scripts/setup.sh (npm ci in clients/web), then reconfigure")
  set(HOI_WEB_BUILT OFF CACHE INTERNAL "")
endif()
