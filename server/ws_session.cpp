#include "server/ws_session.h"

#include <boost/asio/ssl.hpp>
#include <boost/beast/websocket/ssl.hpp>

namespace hoi::srv {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;

namespace {
template <class Stream>
std::string peer_of(Stream& s) {
  boost::system::error_code ec;
  const auto ep = beast::get_lowest_layer(s).socket().remote_endpoint(ec);
  if (ec) return "?";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}
}  // namespace

template <class Stream>
WsSessionT<Stream>::WsSessionT(ServerContext* ctx, Stream stream)
    : Session(ctx, Accept::kAny, peer_of(stream), stream.get_executor(),
              std::is_same_v<Stream, beast::tcp_stream> ? "websocket" : "websocket-tls"),
      ws_(std::move(stream)) {}

template <class Stream>
void WsSessionT<Stream>::run(beast::http::request<beast::http::string_body> request) {
  beast::get_lowest_layer(ws_).expires_never();
  beast::error_code option_ec;
  beast::get_lowest_layer(ws_).socket().set_option(asio::ip::tcp::no_delay(true), option_ec);
  if (ctx_->config->get()->limits.send_buffer_bytes > 0) {
    beast::get_lowest_layer(ws_).socket().set_option(
        asio::socket_base::send_buffer_size(ctx_->config->get()->limits.send_buffer_bytes),
        option_ec);
  }
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "hoi-serverd"); }));
  ws_.read_message_max(ctx_->config->get()->limits.max_message_bytes);
  ws_.binary(true);
  auto req = std::make_shared<beast::http::request<beast::http::string_body>>(std::move(request));
  ws_.async_accept(*req, [self = std::static_pointer_cast<WsSessionT>(shared_from_this()),
                          req](beast::error_code ec) {
    if (ec) {
      self->ctx_->counters->bad_messages.fetch_add(1, std::memory_order_relaxed);
      return;  // a failed handshake: nothing was registered, the socket closes with us
    }
    self->start();
  });
}

template <class Stream>
void WsSessionT<Stream>::start_reading() {
  read_more();
}

template <class Stream>
void WsSessionT<Stream>::read_more() {
  ws_.async_read(buffer_, [self = std::static_pointer_cast<WsSessionT>(shared_from_this())](
                              beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        self->ctx_->counters->oversized_messages.fetch_add(1, std::memory_order_relaxed);
      }
      self->on_transport_closed();
      return;
    }
    const auto data = self->buffer_.cdata();
    const bool go_on =
        self->on_message(std::string_view(static_cast<const char*>(data.data()), data.size()));
    self->buffer_.consume(self->buffer_.size());
    if (go_on) self->read_more();
  });
}

template <class Stream>
void WsSessionT<Stream>::write(const std::vector<OutMessagePtr>& batch) {
  batch_ = &batch;
  write_next(0);
}

template <class Stream>
void WsSessionT<Stream>::write_next(std::size_t index) {
  if (index >= batch_->size()) {
    on_written(true);
    return;
  }
  const std::string_view env = (*batch_)[index]->envelope();
  write_pending_ = true;
  ws_.async_write(asio::buffer(env.data(), env.size()),
                  [self = std::static_pointer_cast<WsSessionT>(shared_from_this()), index](
                      beast::error_code ec, std::size_t) {
                    self->write_pending_ = false;
                    if (ec) {
                      self->on_written(false);
                      return;
                    }
                    self->write_next(index + 1);
                  });
}

// A WebSocket ends with a close frame (RFC 6455 §7): browsers report a connection closed
// without one as abnormal (code 1006). The frame goes out when the stream is open and no
// write is in flight (Beast allows one write at a time; a peer that stopped reading has one
// pending, and gets the plain shutdown); the peer's answer is awaited for at most 2 s.
template <class Stream>
void WsSessionT<Stream>::close_transport() {
  if (!close_sent_ && !write_pending_ && ws_.is_open()) {
    close_sent_ = true;
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(2);
    t.idle_timeout = websocket::stream_base::none();
    t.keep_alive_pings = false;
    ws_.set_option(t);
    ws_.async_close(websocket::close_code::normal,
                    [self = std::static_pointer_cast<WsSessionT>(shared_from_this())](
                        beast::error_code) { self->shutdown_socket(); });
    return;
  }
  shutdown_socket();
}

template <class Stream>
void WsSessionT<Stream>::shutdown_socket() {
  beast::error_code ec;
  beast::get_lowest_layer(ws_).socket().shutdown(asio::ip::tcp::socket::shutdown_both, ec);
  beast::get_lowest_layer(ws_).socket().close(ec);
}

template class WsSessionT<beast::tcp_stream>;
template class WsSessionT<beast::ssl_stream<beast::tcp_stream>>;

}  // namespace hoi::srv
