#pragma once
/// \file
/// One log line per second per kind of bad client input.

#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>

namespace hoi::srv {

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

}  // namespace hoi::srv
