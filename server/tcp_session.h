#pragma once
/// \file
/// A Session over a TCP stream: varint-delimited Envelopes (protocol/framing.h), on a
/// plain socket or inside TLS (`tls:` in room.yaml). A TLS session completes its handshake
/// (within limits.idle_timeout_s) before the protocol starts; a failed handshake is counted
/// and closes the connection.

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/stream.hpp>
#include <boost/asio/steady_timer.hpp>

#include "protocol/framing.h"
#include "server/session.h"

namespace hoi::srv {

template <class Stream>
class TcpSessionT final : public Session {
 public:
  /// `socket` must run on its own strand. TLS streams need `ctx->tls`.
  TcpSessionT(ServerContext* ctx, Accept accept, boost::asio::ip::tcp::socket socket);
  /// Starts the protocol (after the TLS handshake, for TLS); `refuse` as Session::start.
  void open(bool refuse);

 private:
  void start_reading() override;
  void write(const std::vector<OutMessagePtr>& batch) override;
  void close_transport() override;
  void read_more();
  boost::asio::ip::tcp::socket& socket();

  Stream stream_;
  boost::asio::steady_timer handshake_timer_;
  wire::DelimitedReader reader_;
  std::array<char, 16384> buffer_{};
  std::vector<boost::asio::const_buffer> buffers_;
};

using TcpSession = TcpSessionT<boost::asio::ip::tcp::socket>;
using TlsTcpSession = TcpSessionT<boost::asio::ssl::stream<boost::asio::ip::tcp::socket>>;

}  // namespace hoi::srv
