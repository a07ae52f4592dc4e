#pragma once
/// \file
/// VMC output (outputs.vmc in room.yaml): sends each performer's VMC bundles
/// (server/vmc_encoder.h) to the receivers listed for it. UDP, fire and forget: a send never
/// blocks (MSG_DONTWAIT), so a slow or absent receiver costs the solve path one system call;
/// what the kernel refuses is counted (hoi_vmc_send_errors_total), never retried.
///
/// The receiver list follows the live config: when ReloadConfig publishes a new snapshot, the
/// next send resolves it once (addresses are IP literals, checked at load) and keeps using
/// that table until the snapshot changes again, so sending allocates nothing.
///
/// Thread safety: every method may be called from any thread (a mutex guards the table; the
/// workers of different performers send concurrently).

#include <sys/socket.h>

#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "server/counters.h"
#include "server/live_config.h"

namespace hoi::srv {

class VmcSender {
 public:
  /// Both must outlive the sender.
  VmcSender(const LiveConfig* config, Counters* counters);
  ~VmcSender();
  VmcSender(const VmcSender&) = delete;
  VmcSender& operator=(const VmcSender&) = delete;

  /// True when the current config lists a receiver for `performer`.
  bool wants(std::string_view performer);
  /// Sends `datagram` to every receiver of `performer`.
  void send(std::string_view performer, std::string_view datagram);

 private:
  struct Receiver {
    std::string performer;
    sockaddr_storage address{};
    socklen_t length = 0;
    int fd = -1;  // fd4_ or fd6_
  };
  void refresh_locked();

  const LiveConfig* config_;
  Counters* counters_;
  std::mutex mu_;
  std::shared_ptr<const RoomConfig> seen_;  // the snapshot `receivers_` was made from
  std::vector<Receiver> receivers_;
  int fd4_ = -1, fd6_ = -1;  // opened on first use
};

}  // namespace hoi::srv
