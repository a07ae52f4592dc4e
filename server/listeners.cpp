#include "server/listeners.h"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <boost/asio/strand.hpp>
#include <cerrno>
#include <cstring>

#include "core/common/errno_text.h"
#include "protocol/codec.h"

namespace hoi::srv {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;

namespace {
Result<asio::ip::address> parse_address(const Endpoint& e) {
  boost::system::error_code ec;
  std::string host = e.host == "localhost" ? "127.0.0.1" : e.host;
  const auto addr = asio::ip::make_address(host, ec);
  if (ec)
    return invalid_argument("'" + e.host +
                            "' is not an IP address (use e.g. 127.0.0.1, ::1 or 0.0.0.0)");
  return addr;
}
}  // namespace

TcpListener::TcpListener(asio::io_context& io, ServerContext* ctx, Handler handler)
    : io_(io),
      ctx_(ctx),
      handler_(std::move(handler)),
      acceptor_(asio::make_strand(io)),
      backoff_(acceptor_.get_executor()) {}

Status TcpListener::open(const Endpoint& endpoint) {
  HOI_ASSIGN_OR_RETURN(const asio::ip::address addr, parse_address(endpoint));
  const tcp::endpoint ep(addr, endpoint.port);
  boost::system::error_code ec;
  acceptor_.open(ep.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(ep, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    return Status(StatusCode::kUnavailable,
                  "cannot listen on " + endpoint.to_string() + ": " + ec.message());
  return Status();
}

void TcpListener::start() { accept(); }

void TcpListener::close() {
  asio::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->acceptor_.close(ec);
    self->backoff_.cancel();
  });
}

tcp::endpoint TcpListener::local_endpoint() const {
  boost::system::error_code ec;
  return acceptor_.local_endpoint(ec);
}

void TcpListener::accept() {
  // Each connection gets its own strand.
  acceptor_.async_accept(asio::make_strand(io_), [self = shared_from_this()](
                                                     const boost::system::error_code& ec,
                                                     tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !self->acceptor_.is_open()) return;
    if (!ec) {
      const auto config = self->ctx_->config->get();
      const LimitsConfig& lim = config->limits;
      bool over = self->active_->load() >= lim.max_connections;
      if (over) self->ctx_->counters->refused_connections.fetch_add(1, std::memory_order_relaxed);
      boost::system::error_code peer_ec;
      const auto peer = socket.remote_endpoint(peer_ec);
      const std::string address = peer_ec ? std::string("?") : peer.address().to_string();
      const int from_address = self->addresses_->acquire(address);
      auto slot = std::make_unique<ConnectionSlot>(self->active_, self->addresses_, address);
      if (!over && lim.max_connections_per_address > 0 &&
          from_address > lim.max_connections_per_address) {
        over = true;
        self->ctx_->counters->refused_per_address.fetch_add(1, std::memory_order_relaxed);
        self->ctx_->warn.warn("per_address", "connection from " + address + " refused: it holds " +
                                                 std::to_string(from_address - 1) +
                                                 " (limits.max_connections_per_address)");
      }
      self->handler_(std::move(socket), over, std::move(slot));
      self->accept();
      return;
    }
    // E.g. out of file descriptors: retrying at once would spin; wait a little.
    self->ctx_->warn.warn("accept", "accept failed: " + ec.message() + "; retrying in 100 ms");
    self->backoff_.expires_after(std::chrono::milliseconds(100));
    self->backoff_.async_wait([self](const boost::system::error_code& e) {
      if (!e && self->acceptor_.is_open()) self->accept();
    });
  });
}

namespace {
constexpr std::size_t kArenaBlockBytes = 64 * 1024;
std::unique_ptr<google::protobuf::Arena> make_arena(char* block) {
  google::protobuf::ArenaOptions options;
  options.initial_block = block;
  options.initial_block_size = kArenaBlockBytes;
  return std::make_unique<google::protobuf::Arena>(options);
}
}  // namespace

UdpIngest::UdpIngest(asio::io_context& io, ServerContext* ctx)
    : ctx_(ctx),
      socket_(asio::make_strand(io)),
      arena_block_(new char[kArenaBlockBytes]),
      arena_(make_arena(arena_block_.get())) {}

Status UdpIngest::open(const Endpoint& endpoint) {
  HOI_ASSIGN_OR_RETURN(const asio::ip::address addr, parse_address(endpoint));
  const udp::endpoint ep(addr, endpoint.port);
  boost::system::error_code ec;
  socket_.open(ep.protocol(), ec);
  if (!ec) socket_.bind(ep, ec);
  if (ec)
    return Status(StatusCode::kUnavailable,
                  "cannot bind UDP " + endpoint.to_string() + ": " + ec.message());
  // Room for bursts from many rigs (and for a stalled I/O thread): 4 MiB where the process
  // may exceed net.core.rmem_max (root: SO_RCVBUFFORCE), else as much as the kernel allows.
  const int want = 4 << 20;
  if (::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof want) != 0) {
    socket_.set_option(asio::socket_base::receive_buffer_size(want), ec);
  }
  // The kernel's count of datagrams dropped on a full receive buffer comes with every
  // datagram received (SO_RXQ_OVFL): hoi_drops_total{reason="udp_kernel"}.
  const int on = 1;
  if (::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
    spdlog::warn("UDP {}: SO_RXQ_OVFL unavailable ({}); kernel drops will not be counted",
                 endpoint.to_string(), errno_text(errno));
  }
  return Status();
}

void UdpIngest::start() { receive(); }

void UdpIngest::close() {
  asio::post(socket_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->socket_.close(ec);
  });
}

udp::endpoint UdpIngest::local_endpoint() const {
  boost::system::error_code ec;
  return socket_.local_endpoint(ec);
}

// Waits until datagrams are queued, then reads them with recvmsg (Asio's receive does not
// return the ancillary data that carries the kernel's drop count).
void UdpIngest::receive() {
  socket_.async_wait(udp::socket::wait_read,
                     [self = shared_from_this()](const boost::system::error_code& ec) {
                       if (ec == asio::error::operation_aborted || !self->socket_.is_open()) return;
                       if (!ec) self->drain();
                       self->receive();
                     });
}

void UdpIngest::drain() {
  // At most 64 datagrams per wake-up, so one busy socket does not hold the I/O thread.
  for (int i = 0; i < 64; ++i) {
    iovec iov{buffer_.data(), buffer_.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(socket_.native_handle(), &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // EAGAIN: drained (other errors: the wait reports them)
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL &&
          c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t total = 0;
        std::memcpy(&total, CMSG_DATA(c), sizeof total);
        // Cumulative per socket, 32 bits: the difference survives a wrap.
        ctx_->counters->drop_udp_kernel.fetch_add(total - kernel_drops_seen_,
                                                  std::memory_order_relaxed);
        kernel_drops_seen_ = total;
      }
    }
    // A datagram longer than the buffer arrives cut (MSG_TRUNC): it is oversized by definition.
    const std::size_t size = (msg.msg_flags & MSG_TRUNC) != 0 ? wire::kMaxDatagramBytes + 1
                                                              : static_cast<std::size_t>(n);
    handle(size);
  }
}

void UdpIngest::handle(std::size_t n) { handle_datagram(ctx_, arena_.get(), buffer_.data(), n); }

void handle_datagram(ServerContext* ctx_, google::protobuf::Arena* arena, const char* data,
                     std::size_t n) {
  Counters& c = *ctx_->counters;
  arena->Reset();
  auto* in = google::protobuf::Arena::CreateMessage<hoi::v1::Envelope>(arena);
  if (n > wire::kMaxDatagramBytes || !in->ParseFromArray(data, static_cast<int>(n)) ||
      in->body_case() != hoi::v1::Envelope::kFrame) {
    c.drop_bad_datagram.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::shared_ptr<Performer> p = ctx_->room->find_token(in->session_token());
  if (!p) {
    c.drop_unknown_token.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (Status s = p->submit(in->frame(), now_us()); !s.ok()) {
    ctx_->warn.warn("bad_udp_frame",
                    "UDP frame for performer '" + p->name() + "' refused: " + s.message());
    return;
  }
  c.frames_in_udp.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace hoi::srv
