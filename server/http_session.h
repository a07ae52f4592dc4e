#pragma once
/// \file
/// One HTTP/1.1 connection on the daemon's HTTP port (Boost.Beast): the WebSocket upgrade at
/// /v1/stream, and every other request answered by the route table (server/http_router.h;
/// routes marked kWorker run on the worker pool, off the I/O strand). Slow-header protection: a
/// request must arrive whole within min(10 s, limits.idle_timeout_s); headers are limited to 8 KiB
/// and bodies to limits.max_message_bytes.

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "server/context.h"
#include "server/http_router.h"

namespace hoi::srv {

/// `Stream`: beast::tcp_stream, or beast::ssl_stream<beast::tcp_stream> with `tls:` on http
/// (the TLS handshake must complete within the request deadline).
template <class Stream>
class HttpSessionT : public std::enable_shared_from_this<HttpSessionT<Stream>> {
 public:
  HttpSessionT(ServerContext* ctx, const HttpRouter* router, boost::asio::ip::tcp::socket socket);
  void start();
  void adopt_slot(std::unique_ptr<ConnectionSlot> slot) { slot_ = std::move(slot); }

 private:
  void read_request();
  void handle();
  void reply(boost::beast::http::status status, std::string body, const char* content_type);
  void send(boost::beast::http::response<boost::beast::http::string_body> response);

  ServerContext* ctx_;
  const HttpRouter* router_;
  Stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<boost::beast::http::response<boost::beast::http::string_body>> response_;
  std::unique_ptr<ConnectionSlot> slot_;
};

using HttpSession = HttpSessionT<boost::beast::tcp_stream>;
using HttpsSession = HttpSessionT<boost::beast::ssl_stream<boost::beast::tcp_stream>>;

}  // namespace hoi::srv
