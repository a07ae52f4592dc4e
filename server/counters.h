#pragma once
/// \file
/// The daemon's counters and histograms: lock-free, updated from any thread, read by the
/// metrics endpoint and the shutdown summary.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace hoi::srv {

/// Microseconds on the steady clock (CLOCK_MONOTONIC: shared by every process of a host, so
/// a rig and a subscriber on the same machine measure end-to-end latency directly).
inline std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// A histogram over fixed bucket bounds (microseconds), Prometheus style (cumulative on
/// output).
class Histogram {
 public:
  static constexpr std::array<double, 14> kBoundsUs = {
      50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000, 100000, 200000, 500000, 1000000};
  void observe(double value_us);  ///< non-finite or negative values count as 0
  /// Prometheus text lines for `name` (…_bucket{le=…}, …_sum, …_count), values in seconds.
  std::string prometheus(const std::string& name, const std::string& help) const;
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }

 private:
  std::array<std::atomic<std::uint64_t>, kBoundsUs.size() + 1> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_us_{0};
};

struct Counters {
  using C = std::atomic<std::uint64_t>;
  C frames_in{0};  ///< frames accepted (TCP, UDP, WebSocket)
  C frames_in_udp{0};
  C frames_solved{0};
  C poses_out{0};           ///< pose messages handed to subscriber connections
  C drop_stale{0};          ///< latest-frame-wins: a newer frame replaced an unsolved one
  C drop_out_of_order{0};   ///< sequence not newer than the last accepted
  C drop_bad_frame{0};      ///< refused by validation (sizes, NaN, non-unit quaternions)
  C drop_unknown_token{0};  ///< UDP datagrams without a live session token
  C drop_bad_datagram{0};   ///< undecodable, oversized or not a frame
  C drop_udp_kernel{0};     ///< datagrams the kernel dropped on a full receive buffer (SO_RXQ_OVFL)
  C drop_subscriber_queue{0};  ///< a slow subscriber's oldest queued pose was dropped
  C drop_frame_queue{0};       ///< lossless pairs: the per-performer queue overflowed
  C drop_early{0};             ///< frames sent before the Welcome (the performer did not exist yet)
  C solve_failed{0};
  C bad_messages{0};  ///< undecodable or out-of-protocol messages (connection closed)
  C oversized_messages{0};
  C refused_connections{0};  ///< over limits.max_connections
  C auth_failures{0};
  C version_mismatches{0};
  C idle_timeouts{0};
  C queue_overflows{0};  ///< connections closed for leaving over 8 MiB of messages unread
  C connections_opened{0};
  C connections_closed{0};
  C admin_requests{0};
  C map_load_failures{0};    ///< maps refused at start, on ReloadConfig or by a job's install
  C drop_rate_limit{0};      ///< frames over limits.max_frame_rate_hz of their performer
  C refused_per_address{0};  ///< connections over limits.max_connections_per_address
  C slow_requests{0};
  C tls_handshake_failures{0};   ///< HTTP requests not complete within their header/body deadline
  C vmc_bundles_sent{0};         ///< VMC bundles handed to the kernel, one per receiver and pose
  C vmc_send_errors{0};          ///< VMC bundles the kernel refused (no route, full buffer, ...)
  C vmc_frames_in{0};            ///< complete frames from VMC senders handed to their performer
  C drop_vmc_unknown_source{0};  ///< VMC datagrams from an address no inputs.vmc performer has
  C drop_vmc_malformed{0};       ///< VMC datagrams that are no valid OSC (or carry bad values)
  Histogram solve_time;          ///< retarget solve per frame
  Histogram server_latency;      ///< frame received → pose handed to the subscriber queues
};

}  // namespace hoi::srv
