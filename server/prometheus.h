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
/// Queue depths now: messages and bytes waiting in every connection's outbound queue, frames
/// waiting for the solver in every performer's queue.
void append_queue_metrics(std::string* out, std::size_t out_messages, std::size_t out_bytes,
                          std::size_t frames);

}  // namespace hoi::srv
