#pragma once
/// \file
/// GET /metrics: the daemon's counters in Prometheus' text exposition format (0.0.4).

#include <cstdint>
#include <map>
#include <string>

#include "hoi/v1/admin.pb.h"

#include "server/counters.h"
#include "server/room.h"

namespace hoi::srv {

std::string prometheus_metrics(const Counters& counters, const Room& room, std::int64_t started_us);
/// The hoi_jobs{state=...} gauge family.
void append_job_metrics(std::string* out, const std::map<hoi::v1::Job::State, int>& counts);

}  // namespace hoi::srv
