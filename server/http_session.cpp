#include "server/http_session.h"

#include <boost/asio/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <variant>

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
HttpSessionT<Stream>::HttpSessionT(ServerContext* ctx, const HttpRouter* router,
                                   asio::ip::tcp::socket socket)
    : ctx_(ctx), router_(router), stream_(make_stream<Stream>(ctx, std::move(socket))) {}

template <class Stream>
void HttpSessionT<Stream>::start() {
  if constexpr (std::is_same_v<Stream, Plain>) {
    read_request();
  } else {
    const double limit_s = std::min(10.0, ctx_->config->get()->limits.idle_timeout_s);
    beast::get_lowest_layer(stream_).expires_after(
        std::chrono::milliseconds(static_cast<long>(limit_s * 1000)));
    stream_.async_handshake(
        asio::ssl::stream_base::server, [self = this->shared_from_this()](beast::error_code ec) {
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
  beast::get_lowest_layer(stream_).expires_after(
      std::chrono::milliseconds(static_cast<long>(limit_s * 1000)));
  http::async_read(
      stream_, buffer_, *parser_,
      [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) {
          if (ec == http::error::header_limit || ec == http::error::body_limit) {
            self->ctx_->counters->oversized_messages.fetch_add(1, std::memory_order_relaxed);
            self->reply(http::status::payload_too_large, "request too large\n", "text/plain");
            return;
          }
          if (ec == beast::error::timeout) {
            // A request begun and not finished in time (an idle keep-alive connection is not one).
            if (self->parser_->got_some())
              self->ctx_->counters->slow_requests.fetch_add(1, std::memory_order_relaxed);
          } else if (ec != http::error::end_of_stream && ec != asio::error::eof) {
            self->ctx_->counters->bad_messages.fetch_add(1, std::memory_order_relaxed);
          }
          beast::error_code ignored;
          beast::get_lowest_layer(self->stream_)
              .socket()
              .shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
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
    if (HttpRouter::path_of(target) != "/v1/stream") {  // a query is allowed, as for GET
      reply(http::status::not_found, "WebSocket endpoint is /v1/stream\n", "text/plain");
      return;
    }
    auto ws = std::make_shared<WsSessionT<Stream>>(ctx_, std::move(stream_));
    ws->adopt_slot(std::move(slot_));
    ws->run(std::move(req));
    return;
  }
  auto resolved = router_->resolve(req);
  if (auto* error = std::get_if<HttpResponse>(&resolved)) {
    send(std::move(*error));
    return;
  }
  const HttpRouter::Route* route = std::get<const HttpRouter::Route*>(resolved);
  if (route->run == HttpRouter::Run::kWorker) {
    // The handler may block (read and validate a whole map): off the I/O strand.
    auto self = this->shared_from_this();
    auto shared = std::make_shared<const HttpRequest>(std::move(req));
    ctx_->room->run_on_worker([self, route, shared] {
      HttpResponse r = route->handler(*shared);
      asio::post(self->stream_.get_executor(),
                 [self, r = std::move(r)]() mutable { self->send(std::move(r)); });
    });
    return;
  }
  send(route->handler(req));
}

template <class Stream>
void HttpSessionT<Stream>::reply(http::status status, std::string body, const char* content_type) {
  http::response<http::string_body> r(status, 11);
  r.set(http::field::content_type, content_type);
  r.body() = std::move(body);
  r.prepare_payload();
  send(std::move(r));
}

template <class Stream>
void HttpSessionT<Stream>::send(http::response<http::string_body> response) {
  response_ = std::make_shared<http::response<http::string_body>>(std::move(response));
  response_->set(http::field::server, "hoi-serverd");
  response_->keep_alive(false);
  http::async_write(stream_, *response_,
                    [self = this->shared_from_this()](beast::error_code, std::size_t) {
                      beast::error_code ignored;
                      beast::get_lowest_layer(self->stream_)
                          .socket()
                          .shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
                    });
}

template class HttpSessionT<Plain>;
template class HttpSessionT<Tls>;

}  // namespace hoi::srv
