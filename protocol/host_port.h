#pragma once
/// \file
/// HOST:PORT, the one way the daemon's listeners (room.yaml `listen:`) and every client
/// (`--server`) spell an endpoint: "127.0.0.1:7400", "localhost:7400", "[::1]:7400". An IPv6
/// address is always bracketed, as in a URL, so "::1:7400" is refused rather than guessed.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace hoi::wire {

struct HostPort {
  std::string host;  ///< a name or an address, without brackets
  std::uint16_t port = 0;
  /// "host:port", "[v6]:port" when the host holds a ':'.
  std::string to_string() const;
};

/// Which ports parse_host_port accepts.
enum class PortZero : std::uint8_t {
  kAllowed,  ///< a listener: 0 lets the kernel pick one
  kRefused,  ///< a client connecting: 1-65535
};

/// Parses "HOST:PORT" or "[IPV6]:PORT"; invalid_argument saying what is expected otherwise.
Result<HostPort> parse_host_port(std::string_view text, PortZero zero);

}  // namespace hoi::wire
