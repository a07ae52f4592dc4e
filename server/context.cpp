#include "server/context.h"

#include <vector>

#include <spdlog/spdlog.h>

namespace hoi::srv {

void RateLimitedWarn::warn(const char* kind, const std::string& message) {
  const std::int64_t now = now_us();
  std::uint64_t suppressed = 0;
  {
    std::lock_guard lock(mu_);
    State& s = state_[kind];
    if (now - s.last_us < 1'000'000) {
      ++s.suppressed;
      return;
    }
    suppressed = s.suppressed;
    s.suppressed = 0;
    s.last_us = now;
  }
  if (suppressed > 0) {
    spdlog::warn("{} ({} more warnings of this kind suppressed in the last second)", message, suppressed);
  } else {
    spdlog::warn("{}", message);
  }
}

void ServerContext::add_session(std::uint64_t id, const std::shared_ptr<Session>& s) {
  std::lock_guard lock(mu_);
  sessions_[id] = s;
}

void ServerContext::remove_session(std::uint64_t id) {
  bool last = false;
  {
    std::lock_guard lock(mu_);
    sessions_.erase(id);
    last = sessions_.empty() && stopping.load();
  }
  if (last && on_all_closed) on_all_closed();
}

void ServerContext::for_each_session(const std::function<void(const std::shared_ptr<Session>&)>& f) {
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(mu_);
    for (auto& [id, w] : sessions_) {
      if (auto s = w.lock()) live.push_back(std::move(s));
    }
  }
  for (const auto& s : live) f(s);
}

std::size_t ServerContext::session_count() {
  std::lock_guard lock(mu_);
  return sessions_.size();
}

}  // namespace hoi::srv
