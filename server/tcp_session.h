#pragma once
/// \file
/// A Session over a TCP socket: varint-delimited Envelopes (server/protocol/framing.h).

#include <array>

#include <boost/asio/ip/tcp.hpp>

#include "server/protocol/framing.h"
#include "server/session.h"

namespace hoi::srv {

class TcpSession final : public Session {
 public:
  /// `socket` must run on its own strand.
  TcpSession(ServerContext* ctx, Accept accept, boost::asio::ip::tcp::socket socket);

 private:
  void start_reading() override;
  void write(const std::vector<OutMessagePtr>& batch) override;
  void close_transport() override;
  void read_more();

  boost::asio::ip::tcp::socket socket_;
  proto::DelimitedReader reader_;
  std::array<char, 16384> buffer_{};
  std::vector<boost::asio::const_buffer> buffers_;
};

}  // namespace hoi::srv
