#include "clients/stream/stream_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <chrono>
#include <optional>

#include "protocol/codec.h"
#include "protocol/framing.h"
#include "protocol/host_port.h"

namespace hoi::stream {

namespace asio = boost::asio;
namespace beast = boost::beast;
using asio::ip::tcp;

struct StreamClient::Impl {
  asio::io_context io;
  std::optional<tcp::socket> socket;
  std::optional<beast::websocket::stream<tcp::socket>> ws;
  // TLS over `socket` (tls://): reads and writes go through it.
  std::optional<asio::ssl::context> ssl_ctx;
  std::optional<asio::ssl::stream<tcp::socket&>> tls;
  // WebSocket inside TLS (wss://), over `tls`.
  std::optional<beast::websocket::stream<asio::ssl::stream<tcp::socket&>&>> wss;
  wire::DelimitedReader reader{64 << 20};
  beast::flat_buffer ws_buffer;
  std::array<char, 65536> buffer{};
  std::string out;
  // A read outlives a receive() that timed out, so no bytes are lost and a WebSocket stays
  // usable.
  bool read_pending = false;
  bool read_done = false;
  boost::system::error_code read_ec;
  std::size_t read_n = 0;

  // Runs handlers until `done` or the deadline, without cancelling anything.
  bool wait(const bool& done, double timeout_s) {
    io.restart();
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::microseconds(static_cast<long>(timeout_s * 1e6));
    while (!done) {
      if (io.run_one_until(deadline) == 0) break;
    }
    return done;
  }

  tcp::socket& raw() { return ws ? ws->next_layer() : *socket; }
  bool is_ws() const { return ws.has_value() || wss.has_value(); }
  // Calls f with whichever WebSocket stream is open (is_ws() must hold).
  template <class F>
  decltype(auto) on_ws(F&& f) {
    if (wss) return f(*wss);
    return f(*ws);
  }

  // Runs the io_context until `done` or the deadline; cancels what is pending on timeout.
  bool run_until(const bool& done, double timeout_s) {
    io.restart();
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::microseconds(static_cast<long>(timeout_s * 1e6));
    while (!done) {
      if (io.run_one_until(deadline) == 0) break;
    }
    if (done) return true;
    boost::system::error_code ec;
    raw().cancel(ec);
    io.restart();
    io.run();  // let the cancelled operation complete
    return false;
  }
};

StreamClient::StreamClient() : impl_(std::make_unique<Impl>()) {}
StreamClient::~StreamClient() { close(); }

bool StreamClient::websocket() const { return impl_->is_ws(); }

Result<std::unique_ptr<StreamClient>> StreamClient::connect(const std::string& address,
                                                            double timeout_s,
                                                            const std::string& ca_file) {
  std::unique_ptr<StreamClient> c(new StreamClient());
  Impl& m = *c->impl_;
  std::string hostport = address, path;
  const bool wss = address.rfind("wss://", 0) == 0;
  const bool tls_tcp = address.rfind("tls://", 0) == 0;
  const bool ws = address.rfind("ws://", 0) == 0 || wss;
  const bool tls = tls_tcp || wss;
  if (tls_tcp) hostport = address.substr(6);
  if (ws) {
    hostport = address.substr(wss ? 6 : 5);
    const auto slash = hostport.find('/');
    path = slash == std::string::npos ? "/v1/stream" : hostport.substr(slash);
    if (slash != std::string::npos) hostport = hostport.substr(0, slash);
  }
  HOI_ASSIGN_OR_RETURN(const wire::HostPort hp,
                       wire::parse_host_port(hostport, wire::PortZero::kRefused));
  std::string host = hp.host;  // SSL_ctrl below takes a mutable pointer
  const std::uint16_t port = hp.port;
  tcp::resolver resolver(m.io);
  boost::system::error_code ec;
  const auto endpoints = resolver.resolve(host, std::to_string(port), ec);
  if (ec) return Status(StatusCode::kUnavailable, "cannot resolve " + host + ": " + ec.message());
  m.socket.emplace(m.io);
  bool done = false;
  boost::system::error_code result;
  asio::async_connect(*m.socket, endpoints,
                      [&](const boost::system::error_code& e, const tcp::endpoint&) {
                        result = e;
                        done = true;
                      });
  if (!m.run_until(done, timeout_s))
    return Status(StatusCode::kUnavailable, "connecting to " + address + " timed out");
  if (result)
    return Status(StatusCode::kUnavailable,
                  "cannot connect to " + address + ": " + result.message());
  m.socket->set_option(tcp::no_delay(true), ec);
  if (tls) {
    m.ssl_ctx.emplace(asio::ssl::context::tls_client);
    m.ssl_ctx->set_verify_mode(asio::ssl::verify_peer);
    const char* env = std::getenv("HOI_TLS_CA");
    const std::string ca = !ca_file.empty() ? ca_file : (env != nullptr ? env : "");
    if (!ca.empty()) {
      m.ssl_ctx->load_verify_file(ca, ec);
      if (ec) return invalid_argument("cannot load the CA file " + ca + ": " + ec.message());
    } else {
      m.ssl_ctx->set_default_verify_paths(ec);
    }
    m.tls.emplace(*m.socket, *m.ssl_ctx);
    m.tls->set_verify_callback(asio::ssl::host_name_verification(host));
    // SNI (SSL_set_tlsext_host_name is a macro with an old-style cast).
    SSL_ctrl(m.tls->native_handle(), SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name,
             host.data());
    done = false;
    m.tls->async_handshake(asio::ssl::stream_base::client, [&](const boost::system::error_code& e) {
      result = e;
      done = true;
    });
    if (!m.run_until(done, timeout_s))
      return Status(StatusCode::kUnavailable, "TLS handshake timed out");
    if (result)
      return Status(StatusCode::kUnavailable,
                    "TLS handshake with " + address + " failed: " + result.message());
  }
  if (ws) {
    if (wss) {
      m.wss.emplace(*m.tls);
    } else {
      m.ws.emplace(std::move(*m.socket));
      m.socket.reset();
    }
    done = false;
    m.on_ws([&](auto& w) {
      w.binary(true);
      w.read_message_max(64 << 20);
      w.async_handshake(host + ":" + std::to_string(port), path,
                        [&](const boost::system::error_code& e) {
                          result = e;
                          done = true;
                        });
    });
    if (!m.run_until(done, timeout_s))
      return Status(StatusCode::kUnavailable, "WebSocket handshake timed out");
    if (result)
      return Status(StatusCode::kUnavailable,
                    "WebSocket handshake with " + address + " failed: " + result.message());
  }
  return c;
}

Status StreamClient::send(const hoi::v1::Envelope& envelope) {
  Impl& m = *impl_;
  m.out.clear();
  if (m.is_ws()) {
    envelope.SerializeToString(&m.out);
    boost::system::error_code ec;
    m.on_ws([&](auto& w) { w.write(asio::buffer(m.out), ec); });
    if (ec) return Status(StatusCode::kUnavailable, "send failed: " + ec.message());
    return Status();
  }
  wire::append_delimited(envelope, &m.out);
  return send_raw(m.out);
}

Status StreamClient::send_raw(const std::string& bytes) {
  Impl& m = *impl_;
  boost::system::error_code ec;
  if (m.is_ws()) {
    m.on_ws([&](auto& w) { w.write(asio::buffer(bytes), ec); });
  } else if (m.tls) {
    asio::write(*m.tls, asio::buffer(bytes), ec);
  } else {
    asio::write(*m.socket, asio::buffer(bytes), ec);
  }
  if (ec) return Status(StatusCode::kUnavailable, "send failed: " + ec.message());
  return Status();
}

Result<bool> StreamClient::receive(hoi::v1::Envelope* out, double timeout_s) {
  Impl& m = *impl_;
  if (!m.socket && !m.is_ws()) return Status(StatusCode::kUnavailable, "connection closed");
  for (;;) {
    if (!m.is_ws()) {
      std::string_view msg;
      auto got = m.reader.next(&msg);
      if (!got.ok()) return data_loss(got.status().message());
      if (*got) {
        if (!out->ParseFromArray(msg.data(), static_cast<int>(msg.size())))
          return data_loss("undecodable Envelope");
        return true;
      }
    }
    if (!m.read_pending) {
      m.read_pending = true;
      m.read_done = false;
      auto handler = [&m](const boost::system::error_code& e, std::size_t k) {
        m.read_ec = e;
        m.read_n = k;
        m.read_done = true;
      };
      if (m.is_ws()) {
        m.on_ws([&](auto& w) { w.async_read(m.ws_buffer, handler); });
      } else if (m.tls) {
        m.tls->async_read_some(asio::buffer(m.buffer), handler);
      } else {
        m.socket->async_read_some(asio::buffer(m.buffer), handler);
      }
    }
    if (!m.wait(m.read_done, timeout_s)) return false;
    m.read_pending = false;
    const boost::system::error_code result = m.read_ec;
    const std::size_t n = m.read_n;
    if (m.is_ws() && result == beast::websocket::error::closed) {
      const int code = m.on_ws([](auto& w) { return static_cast<int>(w.reason().code); });
      return Status(StatusCode::kUnavailable,
                    "connection closed by the peer: WebSocket close " + std::to_string(code));
    }
    if (result) return Status(StatusCode::kUnavailable, "connection closed: " + result.message());
    if (m.is_ws()) {
      const auto data = m.ws_buffer.cdata();
      const bool ok = out->ParseFromArray(data.data(), static_cast<int>(data.size()));
      m.ws_buffer.consume(m.ws_buffer.size());
      if (!ok) return data_loss("undecodable Envelope");
      return true;
    }
    m.reader.feed(std::string_view(m.buffer.data(), n));
  }
}

Result<hoi::v1::Welcome> StreamClient::hello(const hoi::v1::Hello& hello, double timeout_s) {
  hoi::v1::Envelope e;
  *e.mutable_hello() = hello;
  if (!e.hello().has_version()) {
    e.mutable_hello()->mutable_version()->set_major(wire::kProtocolMajor);
    e.mutable_hello()->mutable_version()->set_minor(wire::kProtocolMinor);
  }
  HOI_RETURN_IF_ERROR(send(e));
  hoi::v1::Envelope reply;
  HOI_ASSIGN_OR_RETURN(const bool got, receive(&reply, timeout_s));
  if (!got)
    return Status(StatusCode::kDeadlineExceeded,
                  "no Welcome within " + std::to_string(timeout_s) + " s");
  if (reply.has_error()) {
    return Status(StatusCode::kFailedPrecondition,
                  "the daemon refused: " + hoi::v1::Error::Code_Name(reply.error().code()) + ": " +
                      reply.error().message());
  }
  if (!reply.has_welcome()) return data_loss("expected a Welcome");
  return reply.welcome();
}

void StreamClient::close_gracefully(double timeout_s) {
  Impl& m = *impl_;
  boost::system::error_code ec;
  if (m.is_ws()) {
    m.on_ws([&](auto& w) { w.close(beast::websocket::close_code::normal, ec); });
  } else if (m.socket) {
    m.socket->shutdown(tcp::socket::shutdown_send, ec);
    hoi::v1::Envelope e;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::microseconds(static_cast<long>(timeout_s * 1e6));
    while (std::chrono::steady_clock::now() < deadline) {
      auto got = receive(&e, timeout_s);
      if (!got.ok() || !*got) break;
    }
  }
  close();
}

void StreamClient::close() {
  if (!impl_) return;
  boost::system::error_code ec;
  if (impl_->ws) {
    impl_->ws->next_layer().shutdown(tcp::socket::shutdown_both, ec);
    impl_->ws->next_layer().close(ec);
    impl_->ws.reset();
  }
  impl_->wss.reset();
  impl_->tls.reset();
  if (impl_->socket) {
    impl_->socket->shutdown(tcp::socket::shutdown_both, ec);
    impl_->socket->close(ec);
    impl_->socket.reset();
  }
}

}  // namespace hoi::stream
