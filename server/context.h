#pragma once
/// \file
/// What every connection of the daemon shares: the room, the counters, the limits, and the
/// registry of live sessions (for shutdown and admin listings).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "server/config.h"
#include "server/counters.h"
#include "server/room.h"

namespace hoi::srv {

class Session;

/// Warnings about bad client input: at most one line per second per kind, with the number
/// suppressed in between, so a flood of garbage cannot flood the log.
class RateLimitedWarn {
 public:
  void warn(const char* kind, const std::string& message);

 private:
  std::mutex mu_;
  struct State {
    std::int64_t last_us = 0;
    std::uint64_t suppressed = 0;
  };
  std::unordered_map<std::string, State> state_;
};

/// Holds one of a listener's connection slots while alive.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::shared_ptr<std::atomic<int>> active) : active_(std::move(active)) {
    if (active_) active_->fetch_add(1);
  }
  ~ConnectionSlot() {
    if (active_) active_->fetch_sub(1);
  }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  std::shared_ptr<std::atomic<int>> active_;
};

struct ServerContext {
  const RoomConfig* config = nullptr;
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
