# hoi-serverd: Boost.Asio/Beast daemon. Links core and proto, never TetGen (licence fence).

add_library(hoi_server admin.cpp child_process.cpp config_reload.cpp http_router.cpp pair_store.cpp placement_store.cpp twirp.cpp jobs.cpp json_reply.cpp registry.cpp config.cpp context.cpp address_table.cpp rate_limited_warn.cpp tokens.cpp counters.cpp http_session.cpp listeners.cpp message.cpp
  prometheus.cpp pair_runtime.cpp performer.cpp room.cpp server.cpp session.cpp tcp_session.cpp web_routes.cpp ws_session.cpp
  vmc_decoder.cpp vmc_encoder.cpp vmc_input.cpp vmc_sender.cpp)
add_library(hoi::server ALIAS hoi_server)
target_link_libraries(hoi_server
  PUBLIC hoi::protocol hoi::retarget hoi::map Boost::headers spdlog::spdlog
  PRIVATE hoi::yaml PkgConfig::LIBLO OpenSSL::SSL OpenSSL::Crypto Threads::Threads hoi_warnings)
target_compile_definitions(hoi_server PUBLIC BOOST_ASIO_NO_DEPRECATED)

add_executable(hoi-serverd main.cpp)
target_link_libraries(hoi-serverd PRIVATE hoi::server CLI11::CLI11 hoi_warnings)
