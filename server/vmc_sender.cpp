#include "server/vmc_sender.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/common/errno_text.h"

namespace hoi::srv {

VmcSender::VmcSender(const LiveConfig* config, Counters* counters)
    : config_(config), counters_(counters) {}

VmcSender::~VmcSender() {
  for (const int fd : {fd4_, fd6_}) {
    if (fd >= 0) ::close(fd);
  }
}

void VmcSender::refresh_locked() {
  std::shared_ptr<const RoomConfig> now = config_->get();
  if (now == seen_) return;
  seen_ = std::move(now);
  receivers_.clear();
  for (const VmcReceiverConfig& rc : seen_->vmc_receivers) {
    Receiver r;
    r.performer = rc.performer;
    auto* v4 = reinterpret_cast<sockaddr_in*>(&r.address);
    auto* v6 = reinterpret_cast<sockaddr_in6*>(&r.address);
    int* fd = nullptr;
    int family = AF_INET;
    if (::inet_pton(AF_INET, rc.host.c_str(), &v4->sin_addr) == 1) {
      v4->sin_family = AF_INET;
      v4->sin_port = htons(rc.port);
      r.length = sizeof(sockaddr_in);
      fd = &fd4_;
    } else if (::inet_pton(AF_INET6, rc.host.c_str(), &v6->sin6_addr) == 1) {
      v6->sin6_family = AF_INET6;
      v6->sin6_port = htons(rc.port);
      r.length = sizeof(sockaddr_in6);
      fd = &fd6_;
      family = AF_INET6;
    } else {  // the config checked it; a bug if it happens
      spdlog::error("outputs.vmc: '{}' is not an IP address; receiver skipped", rc.host);
      continue;
    }
    if (*fd < 0) {
      *fd = ::socket(family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
      if (*fd < 0) {
        spdlog::error("outputs.vmc: cannot open a UDP socket: {}", errno_text(errno));
        continue;
      }
    }
    r.fd = *fd;
    receivers_.push_back(std::move(r));
    spdlog::info("VMC output: performer '{}' to {}:{}", rc.performer, rc.host, rc.port);
  }
}

bool VmcSender::wants(std::string_view performer) {
  std::lock_guard lock(mu_);
  refresh_locked();
  for (const Receiver& r : receivers_) {
    if (r.performer == performer) return true;
  }
  return false;
}

void VmcSender::send(std::string_view performer, std::string_view datagram) {
  if (datagram.empty()) {
    counters_->vmc_send_errors.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::lock_guard lock(mu_);
  refresh_locked();
  for (const Receiver& r : receivers_) {
    if (r.performer != performer) continue;
    const ssize_t n = ::sendto(r.fd, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                               reinterpret_cast<const sockaddr*>(&r.address), r.length);
    (n == static_cast<ssize_t>(datagram.size()) ? counters_->vmc_bundles_sent
                                                : counters_->vmc_send_errors)
        .fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace hoi::srv
