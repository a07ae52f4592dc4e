#include "server/prometheus.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>

namespace hoi::srv {

namespace {

void counter(std::string* out, const char* name, const char* help, std::uint64_t value) {
  char line[96];
  *out += "# HELP ";
  *out += name;
  *out += " ";
  *out += help;
  *out += "\n# TYPE ";
  *out += name;
  *out += " counter\n";
  std::snprintf(line, sizeof line, "%s %llu\n", name, static_cast<unsigned long long>(value));
  *out += line;
}

void gauge(std::string* out, const char* name, const char* help, double value) {
  char line[96];
  *out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " gauge\n";
  std::snprintf(line, sizeof line, "%s %.17g\n", name, value);
  *out += line;
}

double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

}  // namespace

std::string prometheus_metrics(const Counters& c, const Room& room, std::int64_t started_us) {
  std::string out;
  out.reserve(8192);
  counter(&out, "hoi_frames_in_total", "Skeleton frames accepted (all transports).",
          c.frames_in.load());
  counter(&out, "hoi_frames_in_udp_total", "Frame datagrams with a live session token.",
          c.frames_in_udp.load());
  counter(&out, "hoi_frames_solved_total", "Frames retargeted.", c.frames_solved.load());
  counter(&out, "hoi_solve_failures_total",
          "Frames whose solve failed (the last good pose was sent).", c.solve_failed.load());
  counter(&out, "hoi_poses_out_total", "Avatar poses handed to subscriber connections.",
          c.poses_out.load());
  out +=
      "# HELP hoi_drops_total Frames, datagrams and poses dropped, by reason.\n# TYPE "
      "hoi_drops_total counter\n";
  const std::pair<const char*, std::uint64_t> drops[] = {
      {"stale", c.drop_stale.load()},
      {"out_of_order", c.drop_out_of_order.load()},
      {"bad_frame", c.drop_bad_frame.load()},
      {"unknown_token", c.drop_unknown_token.load()},
      {"bad_datagram", c.drop_bad_datagram.load()},
      {"udp_kernel", c.drop_udp_kernel.load()},
      {"subscriber_queue", c.drop_subscriber_queue.load()},
      {"frame_queue", c.drop_frame_queue.load()},
      {"early", c.drop_early.load()},
      {"rate_limit", c.drop_rate_limit.load()},
      {"vmc_unknown_source", c.drop_vmc_unknown_source.load()},
      {"vmc_malformed", c.drop_vmc_malformed.load()},
  };
  char line[128];
  for (const auto& [reason, v] : drops) {
    std::snprintf(line, sizeof line, "hoi_drops_total{reason=\"%s\"} %llu\n", reason,
                  static_cast<unsigned long long>(v));
    out += line;
  }
  counter(&out, "hoi_vmc_bundles_sent_total",
          "VMC bundles sent to outputs.vmc receivers (one per receiver and pose).",
          c.vmc_bundles_sent.load());
  counter(&out, "hoi_vmc_send_errors_total", "VMC bundles the kernel refused to send.",
          c.vmc_send_errors.load());
  counter(&out, "hoi_vmc_frames_in_total", "Complete frames received from VMC senders.",
          c.vmc_frames_in.load());
  counter(&out, "hoi_bad_messages_total", "Undecodable or out-of-protocol messages.",
          c.bad_messages.load());
  counter(&out, "hoi_oversized_messages_total", "Messages over limits.max_message_bytes.",
          c.oversized_messages.load());
  counter(&out, "hoi_refused_connections_total", "Connections refused at limits.max_connections.",
          c.refused_connections.load());
  counter(&out, "hoi_refused_per_address_total",
          "Connections refused at limits.max_connections_per_address.",
          c.refused_per_address.load());
  counter(&out, "hoi_slow_requests_total",
          "HTTP requests not complete within their deadline (slow headers or body).",
          c.slow_requests.load());
  counter(&out, "hoi_tls_handshake_failures_total", "TLS handshakes that failed or timed out.",
          c.tls_handshake_failures.load());
  counter(&out, "hoi_map_load_failures_total", "Maps refused at start, on reload or after a job.",
          c.map_load_failures.load());
  counter(&out, "hoi_version_mismatches_total", "Hellos with an unsupported protocol version.",
          c.version_mismatches.load());
  counter(&out, "hoi_idle_timeouts_total", "Connections closed for silence.",
          c.idle_timeouts.load());
  counter(&out, "hoi_queue_overflows_total", "Connections closed for leaving too much unread.",
          c.queue_overflows.load());
  counter(&out, "hoi_connections_opened_total", "Stream connections opened.",
          c.connections_opened.load());
  counter(&out, "hoi_connections_closed_total", "Stream connections closed.",
          c.connections_closed.load());
  counter(&out, "hoi_admin_requests_total", "Admin RPC calls.", c.admin_requests.load());
  counter(&out, "hoi_auth_failures_total", "Calls and Hellos refused for a missing or wrong token.",
          c.auth_failures.load());
  out += c.solve_time.prometheus("hoi_solve_seconds", "Retarget solve time per frame.");
  out += c.server_latency.prometheus("hoi_server_latency_seconds",
                                     "Frame received to pose handed to the subscriber queues.");
  gauge(&out, "hoi_performers", "Performers in the room (attached or lingering).",
        static_cast<double>(room.performer_count()));
  gauge(&out, "hoi_subscribers", "Subscribed connections.",
        static_cast<double>(room.subscriber_count()));
  gauge(&out, "hoi_pairs", "Object pairs loaded.", static_cast<double>(room.pair_ids().size()));
  gauge(&out, "hoi_process_resident_memory_bytes", "Resident set size.", resident_bytes());
  gauge(&out, "hoi_uptime_seconds", "Seconds since start.",
        static_cast<double>(now_us() - started_us) * 1e-6);
  return out;
}

void append_queue_metrics(std::string* out, std::size_t out_messages, std::size_t out_bytes,
                          std::size_t frames) {
  gauge(out, "hoi_outbound_queued_messages", "Messages waiting in connections' outbound queues.",
        static_cast<double>(out_messages));
  gauge(out, "hoi_outbound_queued_bytes", "Bytes waiting in connections' outbound queues.",
        static_cast<double>(out_bytes));
  gauge(out, "hoi_frames_queued", "Frames waiting for the solver, all performers.",
        static_cast<double>(frames));
}

void append_job_metrics(std::string* out, const std::map<hoi::v1::Job::State, int>& counts) {
  *out +=
      "# HELP hoi_jobs Preprocessing jobs remembered by the daemon, by state.\n# TYPE hoi_jobs "
      "gauge\n";
  for (const auto& [state, n] : counts) {
    std::string name = hoi::v1::Job::State_Name(state);
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    *out += "hoi_jobs{state=\"" + name + "\"} " + std::to_string(n) + "\n";
  }
}

}  // namespace hoi::srv
