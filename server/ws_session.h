#pragma once
/// \file
/// A Session over a WebSocket (Boost.Beast) at /v1/stream: one binary Envelope per message.

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>
#include <boost/beast/websocket.hpp>

#include "server/session.h"

namespace hoi::srv {

/// `Stream`: beast::tcp_stream, or beast::ssl_stream<beast::tcp_stream> (wss://).
template <class Stream>
class WsSessionT final : public Session {
 public:
  WsSessionT(ServerContext* ctx, Stream stream);
  /// Completes the upgrade `request` and starts the session.
  void run(boost::beast::http::request<boost::beast::http::string_body> request);

 private:
  void start_reading() override;
  void write(const std::vector<OutMessagePtr>& batch) override;
  void close_transport() override;
  void read_more();
  void write_next(std::size_t index);
  void shutdown_socket();

  boost::beast::websocket::stream<Stream> ws_;
  boost::beast::flat_buffer buffer_;
  const std::vector<OutMessagePtr>* batch_ = nullptr;
  bool write_pending_ = false;  // an async_write is in flight (on the strand, like every member)
  bool close_sent_ = false;
};

using WsSession = WsSessionT<boost::beast::tcp_stream>;

}  // namespace hoi::srv
