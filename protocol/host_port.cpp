#include "protocol/host_port.h"

#include <charconv>

namespace hoi::wire {

std::string HostPort::to_string() const {
  return host.find(':') != std::string::npos ? "[" + host + "]:" + std::to_string(port)
                                             : host + ":" + std::to_string(port);
}

Result<HostPort> parse_host_port(std::string_view text, PortZero zero) {
  const auto bad = [&](const char* why) {
    return invalid_argument("must be HOST:PORT or [IPV6]:PORT" + std::string(why) + ", got '" +
                            std::string(text) + "'");
  };
  std::string_view host, port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string_view::npos || close + 1 >= text.size() || text[close + 1] != ':')
      return bad("");
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
    if (host.find(':') == std::string_view::npos) return bad(" (brackets are for IPv6 addresses)");
  } else {
    const auto colon = text.find(':');
    if (colon == std::string_view::npos) return bad("");
    if (text.find(':', colon + 1) != std::string_view::npos)
      return bad(" (an IPv6 address goes in brackets)");
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  if (host.empty()) return bad(" (the host is empty)");
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  const unsigned lowest = zero == PortZero::kAllowed ? 0 : 1;
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value < lowest ||
      value > 65535) {
    return bad(zero == PortZero::kAllowed ? " with a port in 0..65535"
                                          : " with a port in 1..65535");
  }
  return HostPort{std::string(host), static_cast<std::uint16_t>(value)};
}

}  // namespace hoi::wire
