#include "server/context.h"

#include <openssl/crypto.h>

#include <cctype>
#include <fstream>

#include <vector>

#include <spdlog/spdlog.h>

namespace hoi::srv {

int AddressTable::acquire(const std::string& address) {
  std::lock_guard lock(mu_);
  return ++counts_[address];
}

void AddressTable::release(const std::string& address) {
  std::lock_guard lock(mu_);
  auto it = counts_.find(address);
  if (it != counts_.end() && --it->second <= 0) counts_.erase(it);
}

bool token_equal(std::string_view given, std::string_view expected) {
  if (expected.empty() || given.size() != expected.size()) return false;
  return CRYPTO_memcmp(given.data(), expected.data(), expected.size()) == 0;
}

Result<std::string> read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return not_found("token file " + path + " does not exist or cannot be read");
  std::string token;
  std::getline(in, token);
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.size() < 16) return invalid_argument("the token in " + path + " is shorter than 16 characters");
  return token;
}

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
