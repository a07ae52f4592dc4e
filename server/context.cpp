#include "server/context.h"

#include <vector>

namespace hoi::srv {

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

void ServerContext::for_each_session(
    const std::function<void(const std::shared_ptr<Session>&)>& f) {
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
