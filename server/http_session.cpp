#include "server/http_session.h"

#include <boost/asio/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

#include "server/ws_session.h"

namespace hoi::srv {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

using Plain = beast::tcp_stream;
using Tls = beast::ssl_stream<beast::tcp_stream>;

namespace {
template <class Stream>
Stream make_stream(ServerContext* ctx, asio::ip::tcp::socket socket);
template <>
Plain make_stream<Plain>(ServerContext*, asio::ip::tcp::socket socket) {
  return Plain(std::move(socket));
}
template <>
Tls make_stream<Tls>(ServerContext* ctx, asio::ip::tcp::socket socket) {
  return Tls(Plain(std::move(socket)), *ctx->tls);
}
}  // namespace

template <class Stream>
HttpSessionT<Stream>::HttpSessionT(ServerContext* ctx, const HttpHooks* hooks, asio::ip::tcp::socket socket)
    : ctx_(ctx), hooks_(hooks), stream_(make_stream<Stream>(ctx, std::move(socket))) {}

template <class Stream>
void HttpSessionT<Stream>::start() {
  if constexpr (std::is_same_v<Stream, Plain>) {
    read_request();
  } else {
    const double limit_s = std::min(10.0, ctx_->config->get()->limits.idle_timeout_s);
    beast::get_lowest_layer(stream_).expires_after(std::chrono::milliseconds(static_cast<long>(limit_s * 1000)));
    stream_.async_handshake(asio::ssl::stream_base::server, [self = this->shared_from_this()](beast::error_code ec) {
      if (ec) {
        self->ctx_->counters->tls_handshake_failures.fetch_add(1, std::memory_order_relaxed);
        self->ctx_->warn.warn("tls", "HTTPS handshake failed: " + ec.message());
        beast::error_code ignored;
        beast::get_lowest_layer(self->stream_).socket().close(ignored);
        return;
      }
      self->read_request();
    });
  }
}

template <class Stream>
void HttpSessionT<Stream>::read_request() {
  parser_.emplace();
  parser_->header_limit(8192);
  parser_->body_limit(ctx_->config->get()->limits.max_message_bytes);
  // Slow-header (and slow-body) protection: the whole request within min(10 s, idle timeout).
  const double limit_s = std::min(10.0, ctx_->config->get()->limits.idle_timeout_s);
  beast::get_lowest_layer(stream_).expires_after(std::chrono::milliseconds(static_cast<long>(limit_s * 1000)));
  http::async_read(stream_, buffer_, *parser_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec == http::error::header_limit || ec == http::error::body_limit) {
        self->ctx_->counters->oversized_messages.fetch_add(1, std::memory_order_relaxed);
        self->reply(http::status::payload_too_large, "request too large\n", "text/plain");
        return;
      }
      if (ec == beast::error::timeout) {
        // A request begun and not finished in time (an idle keep-alive connection is not one).
        if (self->parser_->got_some()) self->ctx_->counters->slow_requests.fetch_add(1, std::memory_order_relaxed);
      } else if (ec != http::error::end_of_stream && ec != asio::error::eof) {
        self->ctx_->counters->bad_messages.fetch_add(1, std::memory_order_relaxed);
      }
      beast::error_code ignored;
      beast::get_lowest_layer(self->stream_).socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
      return;
    }
    self->handle();
  });
}

template <class Stream>
void HttpSessionT<Stream>::handle() {
  http::request<http::string_body> req = parser_->release();
  const std::string target(req.target());
  if (beast::websocket::is_upgrade(req)) {
    if (target != "/v1/stream") {
      reply(http::status::not_found, "WebSocket endpoint is /v1/stream\n", "text/plain");
      return;
    }
    auto ws = std::make_shared<WsSessionT<Stream>>(ctx_, std::move(stream_));
    ws->adopt_slot(std::move(slot_));
    ws->run(std::move(req));
    return;
  }
  if (req.method() == http::verb::post && target.rfind("/twirp/", 0) == 0 && hooks_->admin != nullptr) {
    // The call may read and validate a whole map: off the I/O strand, on the worker pool.
    auto self = this->shared_from_this();
    ctx_->room->run_on_worker([self, target, type = std::string(req[http::field::content_type]),
                               auth = std::string(req[http::field::authorization]), body = std::move(req.body())] {
      HttpReply r = self->hooks_->admin->handle(target, type, auth, body);
      asio::post(self->stream_.get_executor(), [self, r = std::move(r)]() mutable {
        self->reply(static_cast<http::status>(r.status), std::move(r.body), r.content_type.c_str());
      });
    });
    return;
  }
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    reply(http::status::method_not_allowed, "only GET here\n", "text/plain");
    return;
  }
  if (target == "/healthz") {
    reply(http::status::ok, "ok\n", "text/plain");
  } else if (target == "/readyz") {
    const bool ready = hooks_->ready && hooks_->ready();
    reply(ready ? http::status::ok : http::status::service_unavailable, ready ? "ready\n" : "not ready\n",
          "text/plain");
  } else if (target == "/metrics") {
    reply(http::status::ok, hooks_->metrics ? hooks_->metrics() : std::string(), "text/plain; version=0.0.4");
  } else if (hooks_->web != nullptr) {
    const beast::string_view inm = req[http::field::if_none_match];
    auto r = hooks_->web->handle(target, req.method() == http::verb::head, std::string_view(inm.data(), inm.size()));
    if (r) {
      send(std::move(*r));
    } else {
      reply(http::status::not_found, "not found\n", "text/plain");
    }
  } else {
    reply(http::status::not_found, "not found\n", "text/plain");
  }
}

template <class Stream>
void HttpSessionT<Stream>::reply(http::status status, std::string body, const char* content_type) {
  http::response<http::string_body> r(status, 11);
  r.set(http::field::content_type, content_type);
  if (status == http::status::unauthorized) r.set(http::field::www_authenticate, "Bearer");
  r.body() = std::move(body);
  r.prepare_payload();
  send(std::move(r));
}

template <class Stream>
void HttpSessionT<Stream>::send(http::response<http::string_body> response) {
  response_ = std::make_shared<http::response<http::string_body>>(std::move(response));
  response_->set(http::field::server, "hoi-serverd");
  response_->keep_alive(false);
  http::async_write(stream_, *response_, [self = this->shared_from_this()](beast::error_code, std::size_t) {
    beast::error_code ignored;
    beast::get_lowest_layer(self->stream_).socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  });
}

template class HttpSessionT<Plain>;
template class HttpSessionT<Tls>;

}  // namespace hoi::srv
