#pragma once
/// \file
/// The one owner of the room config the daemon serves: an immutable snapshot, swapped whole
/// by ReloadConfig. Every reader (the room, the admin RPC, the viewer's `/v1/room`, the
/// listeners and sessions) asks for the current snapshot when it needs one and keeps the
/// shared pointer only as long as it uses it, so nothing holds a copy that can go stale.
///
/// Thread safety: get() and publish() may be called from any thread; a snapshot never changes
/// once published. Publishers are serialized by the caller (ReloadConfig holds its own lock).

#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "server/config.h"

namespace hoi::srv {

class LiveConfig {
 public:
  explicit LiveConfig(RoomConfig initial)
      : current_(std::make_shared<const RoomConfig>(std::move(initial))) {}
  LiveConfig(const LiveConfig&) = delete;
  LiveConfig& operator=(const LiveConfig&) = delete;

  /// The snapshot in force now (never null).
  std::shared_ptr<const RoomConfig> get() const {
    std::lock_guard lock(mu_);
    return current_;
  }

  /// Called with every new snapshot before readers can see it (say, to load the files it
  /// names), on the publisher's thread. Register before serving.
  void on_publish(std::function<void(const RoomConfig&)> prepare) {
    prepare_.push_back(std::move(prepare));
  }

  /// Makes `next` the current snapshot. Readers holding the previous one keep it until they
  /// drop their pointer.
  void publish(RoomConfig next) {
    auto snapshot = std::make_shared<const RoomConfig>(std::move(next));
    for (const auto& prepare : prepare_) prepare(*snapshot);
    {
      std::lock_guard lock(mu_);
      current_.swap(snapshot);
    }
    // The previous snapshot (in `snapshot` now) is released outside the lock.
  }

 private:
  // A mutex, not std::atomic<std::shared_ptr>: libstdc++ 12's atomic shared_ptr releases the
  // lock bit of load() with relaxed order, so a load and the next store are not ordered under
  // the memory model (ThreadSanitizer reports the pair: a performer's VMC check against a
  // ReloadConfig). A mutex held for one pointer copy costs tens of nanoseconds here.
  mutable std::mutex mu_;
  std::shared_ptr<const RoomConfig> current_;
  std::vector<std::function<void(const RoomConfig&)>> prepare_;
};

}  // namespace hoi::srv
