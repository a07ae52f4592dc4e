#pragma once
/// \file
/// hoi-serverd's process: binds the listeners of a RoomConfig, runs the I/O threads and the
/// retarget worker pool, and shuts down in order on SIGINT/SIGTERM (stop accepting, a fatal
/// UNAVAILABLE Error to every client, drain, join, exit 0). SIGHUP reopens the log file.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "server/config.h"

namespace hoi::srv {

struct ServerOptions {
  std::string ready_file;   ///< written once every listener is up: "ROLE HOST:PORT" lines
  std::string config_path;  ///< the room.yaml ReloadConfig re-reads (empty: embedded default)
  std::string preprocess;   ///< the hoi-preprocess binary background jobs run
};

class Server {
 public:
  explicit Server(RoomConfig config, ServerOptions options = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Loads the pairs, binds every listener (failing before serving anything if one cannot
  /// be bound), serves until a signal or stop(); returns the process exit code.
  int run();
  /// Starts the orderly shutdown (thread-safe).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sets up spdlog from `log` (stderr, plus a rotating file if named). Called again on SIGHUP.
Status setup_logging(const LogConfig& log);

}  // namespace hoi::srv
