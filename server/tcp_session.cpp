#include "server/tcp_session.h"

#include <boost/asio/write.hpp>

namespace hoi::srv {

namespace asio = boost::asio;

namespace {
std::string peer_of(const asio::ip::tcp::socket& s) {
  boost::system::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "?";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}
}  // namespace

TcpSession::TcpSession(ServerContext* ctx, Accept accept, asio::ip::tcp::socket socket)
    : Session(ctx, accept, peer_of(socket), socket.get_executor(), "tcp"), socket_(std::move(socket)),
      reader_(ctx->config->limits.max_message_bytes) {
  boost::system::error_code ec;
  socket_.set_option(asio::ip::tcp::no_delay(true), ec);  // poses are small and latency-bound
  if (ctx->config->limits.send_buffer_bytes > 0) {
    socket_.set_option(asio::socket_base::send_buffer_size(ctx->config->limits.send_buffer_bytes), ec);
  }
  buffers_.reserve(64);
}

void TcpSession::start_reading() { read_more(); }

void TcpSession::read_more() {
  socket_.async_read_some(asio::buffer(buffer_), [self = std::static_pointer_cast<TcpSession>(shared_from_this())](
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
        if (size) self->ctx_->counters->oversized_messages.fetch_add(1, std::memory_order_relaxed);
        self->fail(size ? hoi::v1::Error::RESOURCE_EXHAUSTED : hoi::v1::Error::BAD_MESSAGE, got.status().message(),
                   true);
        return;
      }
      if (!*got) break;
      if (!self->on_message(msg)) return;
    }
    self->read_more();
  });
}

void TcpSession::write(const std::vector<OutMessagePtr>& batch) {
  buffers_.clear();
  for (const OutMessagePtr& m : batch) buffers_.emplace_back(m->bytes.data(), m->bytes.size());
  asio::async_write(socket_, buffers_,
                    [self = std::static_pointer_cast<TcpSession>(shared_from_this())](
                        const boost::system::error_code& ec, std::size_t) { self->on_written(!ec); });
}

void TcpSession::close_transport() {
  boost::system::error_code ec;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ec);
  socket_.close(ec);
}

}  // namespace hoi::srv
