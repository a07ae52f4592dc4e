#include "server/tcp_session.h"

#include <spdlog/spdlog.h>

#include <boost/asio/ssl.hpp>
#include <boost/asio/write.hpp>

namespace hoi::srv {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using TlsStream = asio::ssl::stream<tcp::socket>;

namespace {

std::string peer_of(const tcp::socket& s) {
  boost::system::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "?";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

template <class Stream>
Stream make_stream(ServerContext* ctx, tcp::socket socket);
template <>
tcp::socket make_stream<tcp::socket>(ServerContext*, tcp::socket socket) {
  return socket;
}
template <>
TlsStream make_stream<TlsStream>(ServerContext* ctx, tcp::socket socket) {
  return TlsStream(std::move(socket), *ctx->tls);
}

}  // namespace

template <class Stream>
TcpSessionT<Stream>::TcpSessionT(ServerContext* ctx, Accept accept, tcp::socket socket)
    : Session(ctx, accept, peer_of(socket), socket.get_executor(),
              std::is_same_v<Stream, tcp::socket> ? "tcp" : "tls"),
      stream_(make_stream<Stream>(ctx, std::move(socket))),
      handshake_timer_(this->socket().get_executor()),
      reader_(ctx->config->get()->limits.max_message_bytes) {
  boost::system::error_code ec;
  this->socket().set_option(tcp::no_delay(true), ec);  // poses are small and latency-bound
  if (ctx->config->get()->limits.send_buffer_bytes > 0) {
    this->socket().set_option(
        asio::socket_base::send_buffer_size(ctx->config->get()->limits.send_buffer_bytes), ec);
  }
  buffers_.reserve(64);
}

template <class Stream>
tcp::socket& TcpSessionT<Stream>::socket() {
  if constexpr (std::is_same_v<Stream, tcp::socket>) {
    return stream_;
  } else {
    return stream_.next_layer();
  }
}

template <class Stream>
void TcpSessionT<Stream>::open(bool refuse) {
  if constexpr (std::is_same_v<Stream, tcp::socket>) {
    start(refuse);
  } else {
    auto self = std::static_pointer_cast<TcpSessionT>(shared_from_this());
    handshake_timer_.expires_after(std::chrono::milliseconds(
        static_cast<long>(ctx_->config->get()->limits.idle_timeout_s * 1000)));
    handshake_timer_.async_wait([self](const boost::system::error_code& ec) {
      if (!ec) {
        boost::system::error_code ignored;
        self->socket().close(ignored);  // the handshake below fails and ends the session
      }
    });
    stream_.async_handshake(
        asio::ssl::stream_base::server, [self, refuse](const boost::system::error_code& ec) {
          self->handshake_timer_.cancel();
          if (ec) {
            self->ctx_->counters->tls_handshake_failures.fetch_add(1, std::memory_order_relaxed);
            self->ctx_->warn.warn("tls",
                                  "TLS handshake with " + self->peer_ + " failed: " + ec.message());
            boost::system::error_code ignored;
            self->socket().close(ignored);
            return;
          }
          self->start(refuse);
        });
  }
}

template <class Stream>
void TcpSessionT<Stream>::start_reading() {
  read_more();
}

template <class Stream>
void TcpSessionT<Stream>::read_more() {
  stream_.async_read_some(
      asio::buffer(buffer_), [self = std::static_pointer_cast<TcpSessionT>(shared_from_this())](
                                 const boost::system::error_code& ec, std::size_t n) {
        if (ec) {
          self->on_transport_closed();
          return;
        }
        self->reader_.feed(std::string_view(self->buffer_.data(), n));
        for (;;) {
          std::string_view msg;
          auto got = self->reader_.next(&msg);
          if (!got.ok()) {
            const bool size = got.status().code() == StatusCode::kResourceExhausted;
            // fail() counts BAD_MESSAGE itself; an oversized message has its own counter.
            if (size)
              self->ctx_->counters->oversized_messages.fetch_add(1, std::memory_order_relaxed);
            self->fail(size ? hoi::v1::Error::RESOURCE_EXHAUSTED : hoi::v1::Error::BAD_MESSAGE,
                       got.status().message(), true);
            return;
          }
          if (!*got) break;
          if (!self->on_message(msg)) return;
        }
        self->read_more();
      });
}

template <class Stream>
void TcpSessionT<Stream>::write(const std::vector<OutMessagePtr>& batch) {
  buffers_.clear();
  for (const OutMessagePtr& m : batch) buffers_.emplace_back(m->bytes.data(), m->bytes.size());
  asio::async_write(
      stream_, buffers_,
      [self = std::static_pointer_cast<TcpSessionT>(shared_from_this())](
          const boost::system::error_code& ec, std::size_t) { self->on_written(!ec); });
}

template <class Stream>
void TcpSessionT<Stream>::close_transport() {
  boost::system::error_code ec;
  socket().shutdown(tcp::socket::shutdown_both, ec);
  socket().close(ec);
}

template class TcpSessionT<tcp::socket>;
template class TcpSessionT<TlsStream>;

}  // namespace hoi::srv
