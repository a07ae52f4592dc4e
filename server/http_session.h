#pragma once
/// \file
/// One HTTP/1.1 connection on the daemon's HTTP port (Boost.Beast): GET /healthz, /readyz,
/// /metrics, the WebSocket upgrade at /v1/stream, and the viewer routes of WebRoutes (`/`,
/// `/v1/room`, `/v1/objects/{id}/mesh`). Slow-header protection: a request must
/// arrive whole within 10 s; headers are limited to 8 KiB and bodies to
/// limits.max_message_bytes.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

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

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(ServerContext* ctx, const HttpHooks* hooks, boost::asio::ip::tcp::socket socket);
  void start();
  void adopt_slot(std::unique_ptr<ConnectionSlot> slot) { slot_ = std::move(slot); }

 private:
  void read_request();
  void handle();
  void reply(boost::beast::http::status status, std::string body, const char* content_type);
  void send(boost::beast::http::response<boost::beast::http::string_body> response);

  ServerContext* ctx_;
  const HttpHooks* hooks_;
  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<boost::beast::http::response<boost::beast::http::string_body>> response_;
  std::unique_ptr<ConnectionSlot> slot_;
};

}  // namespace hoi::srv
