#pragma once
/// \file
/// GET /metrics: the daemon's counters in Prometheus' text exposition format (0.0.4).

#include <cstdint>
#include <string>

#include "server/counters.h"
#include "server/room.h"

namespace hoi::srv {

std::string prometheus_metrics(const Counters& counters, const Room& room, std::int64_t started_us);

}  // namespace hoi::srv
