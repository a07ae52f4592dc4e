#include "server/address_table.h"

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

}  // namespace hoi::srv
