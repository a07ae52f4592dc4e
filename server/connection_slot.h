#pragma once
/// \file
/// A listener's connection slot, held by a connection while it is open.

#include <atomic>
#include <memory>
#include <string>

#include "server/address_table.h"

namespace hoi::srv {

/// Holds one of a listener's connection slots (and its source address's) while alive.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::shared_ptr<std::atomic<int>> active,
                          std::shared_ptr<AddressTable> table = nullptr, std::string address = {})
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

}  // namespace hoi::srv
