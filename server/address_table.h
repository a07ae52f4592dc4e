#pragma once
/// \file
/// How many connections each source address holds on one listener.

#include <mutex>
#include <string>
#include <unordered_map>

namespace hoi::srv {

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

}  // namespace hoi::srv
