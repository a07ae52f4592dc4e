#pragma once
/// \file
/// One HTTP/1.1 connection on the daemon's HTTP port (Boost.Beast): GET /healthz, /readyz,
/// /metrics, the WebSocket upgrade at /v1/stream, and the viewer routes of WebRoutes (`/`,
/// `/v1/room`, `/v1/objects/{id}/mesh`). Slow-header protection: a request must
/// arrive whole within min(10 s, limits.idle_timeout_s); headers are limited to 8 KiB and bodies to
/// limits.max_message_bytes.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>

#include "server/admin.h"
#include "server/context.h"
#include "server/web_routes.h"

namespace hoi::srv {

/// What the HTTP endpoints need from the daemon.
struct HttpHooks {
  std::function<std::string()> metrics;  ///< Prometheus text
  std::function<bool()> ready;           ///< maps loaded and listeners up
  AdminService* admin = nullptr;         ///< POST /twirp/hoi.v1.Admin/* (null: 404)
  const WebRoutes* web = nullptr;        ///< the viewer and its API; null: not served
};

/// `Stream`: beast::tcp_stream, or beast::ssl_stream<beast::tcp_stream> with `tls:` on http
/// (the TLS handshake must complete within the request deadline).
template <class Stream>
class HttpSessionT : public std::enable_shared_from_this<HttpSessionT<Stream>> {
 public:
  HttpSessionT(ServerContext* ctx, const HttpHooks* hooks, boost::asio::ip::tcp::socket socket);
  void start();
  void adopt_slot(std::unique_ptr<ConnectionSlot> slot) { slot_ = std::move(slot); }

 private:
  void read_request();
  void handle();
  void reply(boost::beast::http::status status, std::string body, const char* content_type);
  void send(boost::beast::http::response<boost::beast::http::string_body> response);

  ServerContext* ctx_;
  const HttpHooks* hooks_;
  Stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<boost::beast::http::response<boost::beast::http::string_body>> response_;
  std::unique_ptr<ConnectionSlot> slot_;
};

using HttpSession = HttpSessionT<boost::beast::tcp_stream>;
using HttpsSession = HttpSessionT<boost::beast::ssl_stream<boost::beast::tcp_stream>>;

}  // namespace hoi::srv
