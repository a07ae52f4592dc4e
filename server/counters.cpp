#include "server/counters.h"

#include <cmath>
#include <cstdio>

namespace hoi::srv {

void Histogram::observe(double value_us) {
  if (!std::isfinite(value_us) || value_us < 0) value_us = 0;
  std::size_t i = 0;
  while (i < kBoundsUs.size() && value_us > kBoundsUs[i]) ++i;
  buckets_[i].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_us_.fetch_add(static_cast<std::uint64_t>(value_us < 0 ? 0 : value_us),
                    std::memory_order_relaxed);
}

std::string Histogram::prometheus(const std::string& name, const std::string& help) const {
  std::string out = "# HELP " + name + " " + help + "\n# TYPE " + name + " histogram\n";
  std::uint64_t cumulative = 0;
  char line[160];
  for (std::size_t i = 0; i <= kBoundsUs.size(); ++i) {
    cumulative += buckets_[i].load(std::memory_order_relaxed);
    if (i < kBoundsUs.size()) {
      std::snprintf(line, sizeof line, "%s_bucket{le=\"%g\"} %llu\n", name.c_str(),
                    kBoundsUs[i] * 1e-6, static_cast<unsigned long long>(cumulative));
    } else {
      std::snprintf(line, sizeof line, "%s_bucket{le=\"+Inf\"} %llu\n", name.c_str(),
                    static_cast<unsigned long long>(cumulative));
    }
    out += line;
  }
  std::snprintf(line, sizeof line, "%s_sum %.6f\n%s_count %llu\n", name.c_str(),
                static_cast<double>(sum_us_.load(std::memory_order_relaxed)) * 1e-6, name.c_str(),
                static_cast<unsigned long long>(cumulative));
  out += line;
  return out;
}

}  // namespace hoi::srv
