#pragma once
/// \file
/// The daemon's listeners: a TCP acceptor that makes one session per connection (each on
/// its own strand), with a connection limit, and the UDP frame ingest.

#include <google/protobuf/arena.h>

#include <array>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <memory>

#include "server/context.h"

namespace hoi::srv {

class TcpListener : public std::enable_shared_from_this<TcpListener> {
 public:
  /// `on_accept(socket, over_limit, slot)` takes the connection; the session keeps `slot`
  /// (its share of the listener's and its address's connection counts) for its life.
  /// over_limit: limits.max_connections or max_connections_per_address is reached.
  using Handler = std::function<void(boost::asio::ip::tcp::socket, bool over_limit,
                                     std::unique_ptr<ConnectionSlot> slot)>;
  TcpListener(boost::asio::io_context& io, ServerContext* ctx, Handler handler);
  /// Binds and listens; the error names the endpoint.
  Status open(const Endpoint& endpoint);
  void start();
  void close();
  boost::asio::ip::tcp::endpoint local_endpoint() const;
  /// Connections currently open through this listener.
  std::shared_ptr<std::atomic<int>> active() const { return active_; }

 private:
  void accept();
  boost::asio::io_context& io_;
  ServerContext* ctx_;
  Handler handler_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer backoff_;  // after an accept error (e.g. out of descriptors)
  std::shared_ptr<std::atomic<int>> active_ = std::make_shared<std::atomic<int>>(0);
  std::shared_ptr<AddressTable> addresses_ = std::make_shared<AddressTable>();
};

/// One UDP datagram: an Envelope with a frame and a live session token goes to its performer;
/// anything else is dropped and counted. `arena` is reset first (no heap allocation).
void handle_datagram(ServerContext* ctx, google::protobuf::Arena* arena, const char* data,
                     std::size_t n);

/// Frames over UDP: one Envelope per datagram with a live session token.
class UdpIngest : public std::enable_shared_from_this<UdpIngest> {
 public:
  UdpIngest(boost::asio::io_context& io, ServerContext* ctx);
  Status open(const Endpoint& endpoint);
  void start();
  void close();
  boost::asio::ip::udp::endpoint local_endpoint() const;

 private:
  void receive();
  void drain();
  void handle(std::size_t n);
  ServerContext* ctx_;
  boost::asio::ip::udp::socket socket_;
  std::uint32_t kernel_drops_seen_ = 0;  // its cumulative count at the last datagram
  std::array<char, 2048> buffer_{};
  // Datagrams are parsed on an arena reset per datagram: no heap allocation per frame.
  std::unique_ptr<char[]> arena_block_;
  std::unique_ptr<google::protobuf::Arena> arena_;
};

}  // namespace hoi::srv
