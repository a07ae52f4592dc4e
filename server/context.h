#pragma once
/// \file
/// What every connection of the daemon shares: the room, the counters, the live config, and
/// the registry of live sessions (for shutdown and admin listings). The small helpers it
/// holds or hands out have their own headers (included here for the sessions' convenience).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

#include "server/connection_slot.h"
#include "server/counters.h"
#include "server/live_config.h"
#include "server/rate_limited_warn.h"
#include "server/room.h"
#include "server/tokens.h"

namespace boost::asio::ssl {
class context;
}

namespace hoi::srv {

class Session;

struct ServerContext {
  /// The room config in force (ReloadConfig swaps it); ask it each time, keep no copy.
  LiveConfig* config = nullptr;
  /// TLS (tls: in room.yaml): the server certificate and key, or null.
  boost::asio::ssl::context* tls = nullptr;
  /// Room tokens (empty: that role needs none). Never logged.
  std::string rig_token, subscriber_token;
  Room* room = nullptr;
  Counters* counters = nullptr;
  std::uint16_t udp_port = 0;
  std::atomic<std::uint64_t> next_session{1};
  std::atomic<bool> stopping{false};
  RateLimitedWarn warn;

  /// Live sessions, by id (weak: a session ends when its connection does).
  void add_session(std::uint64_t id, const std::shared_ptr<Session>& s);
  void remove_session(std::uint64_t id);
  /// Calls `f` for every live session.
  void for_each_session(const std::function<void(const std::shared_ptr<Session>&)>& f);
  std::size_t session_count();
  /// Called when the last session ends while stopping.
  std::function<void()> on_all_closed;

 private:
  std::mutex mu_;
  std::unordered_map<std::uint64_t, std::weak_ptr<Session>> sessions_;
};

}  // namespace hoi::srv
