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
#include <string_view>
#include <unordered_map>

#include "server/live_config.h"
#include "server/counters.h"
#include "server/room.h"

namespace boost::asio::ssl {
class context;
}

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
/// Connections per source address on one listener (limits.max_connections_per_address).
class AddressTable {
 public:
  /// Counts one more connection from `address`; returns the count including it.
  int acquire(const std::string& address);
  void release(const std::string& address);

 private:
  std::mutex mu_;
  std::unordered_map<std::string, int> counts_;
};

/// Holds one of a listener's connection slots (and its source address's) while alive.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::shared_ptr<std::atomic<int>> active, std::shared_ptr<AddressTable> table = nullptr,
                          std::string address = {})
      : active_(std::move(active)), table_(std::move(table)), address_(std::move(address)) {
    if (active_) active_->fetch_add(1);
  }
  ~ConnectionSlot() {
    if (active_) active_->fetch_sub(1);
    if (table_) table_->release(address_);
  }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  std::shared_ptr<std::atomic<int>> active_;
  std::shared_ptr<AddressTable> table_;  // acquired by the listener for this connection
  std::string address_;
};

/// Constant-time token comparison (the time depends on the lengths only). An empty
/// `expected` matches nothing.
bool token_equal(std::string_view given, std::string_view expected);
/// Reads a token file (the first line, trailing whitespace dropped; at least 16 characters).
Result<std::string> read_token_file(const std::string& path);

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
