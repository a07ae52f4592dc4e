# The daemon tests make their assets (and run jobs) with hoi-preprocess. HOI_PREPROCESS_FOR_TESTS
# points them at a prebuilt one instead of this tree's (scripts/test.sh's ThreadSanitizer run
# uses the release build's, so the offline stage need not be built again under TSan; the
# daemon is what is checked there).
set(HOI_PREPROCESS_FOR_TESTS "" CACHE FILEPATH "Prebuilt hoi-preprocess for the daemon tests")
if(HOI_PREPROCESS_FOR_TESTS)
  set(HOI_TEST_PREPROCESS "${HOI_PREPROCESS_FOR_TESTS}")
  set(HOI_TEST_PREPROCESS_TARGET "")
else()
  set(HOI_TEST_PREPROCESS "$<TARGET_FILE:hoi-preprocess>")
  set(HOI_TEST_PREPROCESS_TARGET hoi-preprocess)
endif()
hoi_add_test(server_protocol_test SOURCES protocol_test.cpp LIBS hoi::protocol hoi::body)
hoi_add_test(server_config_test SOURCES config_test.cpp LIBS hoi::server)
hoi_add_test(server_json_reply_test SOURCES json_reply_test.cpp LIBS hoi::server)
hoi_add_test(server_http_router_test SOURCES http_router_test.cpp LIBS hoi::server)
hoi_add_test(server_child_process_test SOURCES child_process_test.cpp LIBS hoi::server)
# Outbound messages are pooled: the test counts heap allocations per published pose.
hoi_add_test(server_message_test SOURCES message_test.cpp ../core/allocation_counter.cpp LIBS hoi::server Threads::Threads)
target_include_directories(server_message_test PRIVATE ${PROJECT_SOURCE_DIR})
hoi_add_test(server_daemon_test SOURCES daemon_test.cpp daemon_harness.cpp
  LIBS hoi::server hoi::stream_client hoi::assets Boost::headers)
target_include_directories(server_daemon_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_daemon_test PRIVATE
  HOI_SERVERD_BIN="$<TARGET_FILE:hoi-serverd>"
  HOI_PREPROCESS_BIN="${HOI_TEST_PREPROCESS}"
  HOI_RIG_BIN="$<TARGET_FILE:hoi-rig>"
  HOI_SUB_BIN="$<TARGET_FILE:hoi-sub>"
  HOI_RETARGET_BIN="$<TARGET_FILE:hoi-retarget>")
add_dependencies(server_daemon_test hoi-serverd hoi-rig hoi-sub hoi-retarget ${HOI_TEST_PREPROCESS_TARGET})
hoi_add_test(server_admin_test SOURCES admin_test.cpp daemon_harness.cpp
  LIBS hoi::server hoi::stream_client Boost::headers)
target_include_directories(server_admin_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_admin_test PRIVATE
  HOI_SERVERD_BIN="$<TARGET_FILE:hoi-serverd>"
  HOI_PREPROCESS_BIN="${HOI_TEST_PREPROCESS}"
  HOI_RIG_BIN="$<TARGET_FILE:hoi-rig>")
add_dependencies(server_admin_test hoi-serverd hoi-rig ${HOI_TEST_PREPROCESS_TARGET})

# The viewer's routes (server/web_routes.h): unit tests of WebRoutes, then the real daemon.
hoi_add_test(server_web_test SOURCES web_routes_test.cpp daemon_harness.cpp LIBS hoi::server Boost::headers)
target_include_directories(server_web_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_web_test PRIVATE
  HOI_SERVERD_BIN="$<TARGET_FILE:hoi-serverd>"
  HOI_PREPROCESS_BIN="${HOI_TEST_PREPROCESS}")
add_dependencies(server_web_test hoi-serverd ${HOI_TEST_PREPROCESS_TARGET})

# VMC (server/vmc_*.h): the encoder and decoder alone, then the daemon against liblo-tools'
# oscdump and oscsend (the daemon tests skip when those are missing; scripts/setup.sh installs them).
find_program(HOI_OSCDUMP oscdump)
find_program(HOI_OSCSEND oscsend)
foreach(tool OSCDUMP OSCSEND)
  if(NOT HOI_${tool})
    set(HOI_${tool} "")
  endif()
endforeach()
hoi_add_test(server_vmc_test SOURCES vmc_test.cpp ../core/allocation_counter.cpp
  LIBS hoi::server hoi::assets PkgConfig::LIBLO)
target_include_directories(server_vmc_test PRIVATE ${PROJECT_SOURCE_DIR})
hoi_add_test(server_vmc_daemon_test SOURCES vmc_daemon_test.cpp daemon_harness.cpp
  LIBS hoi::server hoi::stream_client hoi::assets PkgConfig::LIBLO Boost::headers)
target_include_directories(server_vmc_daemon_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_vmc_daemon_test PRIVATE
  HOI_SERVERD_BIN="$<TARGET_FILE:hoi-serverd>"
  HOI_PREPROCESS_BIN="${HOI_TEST_PREPROCESS}"
  HOI_OSCDUMP_BIN="${HOI_OSCDUMP}"
  HOI_OSCSEND_BIN="${HOI_OSCSEND}")
add_dependencies(server_vmc_daemon_test hoi-serverd ${HOI_TEST_PREPROCESS_TARGET})
