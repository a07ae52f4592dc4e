#include "server/rate_limited_warn.h"

#include <spdlog/spdlog.h>

#include "server/counters.h"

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
    spdlog::warn("{} ({} more warnings of this kind suppressed in the last second)", message,
                 suppressed);
  } else {
    spdlog::warn("{}", message);
  }
}

}  // namespace hoi::srv
