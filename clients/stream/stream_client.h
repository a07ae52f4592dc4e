#pragma once
/// \file
/// A blocking client connection to hoi-serverd for tools and tests: TCP with the delimited
/// framing (HOST:PORT, or tls://HOST:PORT inside TLS), or WebSocket (ws://HOST:PORT/v1/stream,
/// or wss://HOST:PORT/v1/stream inside TLS).
/// Every wait has a deadline. TLS verifies the daemon's certificate and host name against
/// `ca_file`, else $HOI_TLS_CA, else the system's trust store.
///
/// Thread safety: one StreamClient per thread.

#include <memory>
#include <string>

#include "core/common/status.h"
#include "hoi/v1/stream.pb.h"

namespace hoi::stream {

class StreamClient {
 public:
  /// `address`: "HOST:PORT" (TCP), "tls://HOST:PORT" (TCP in TLS), "ws://HOST:PORT/PATH"
  /// (WebSocket) or "wss://HOST:PORT/PATH" (WebSocket in TLS).
  static Result<std::unique_ptr<StreamClient>> connect(const std::string& address,
                                                       double timeout_s = 5.0,
                                                       const std::string& ca_file = "");
  ~StreamClient();
  StreamClient(const StreamClient&) = delete;
  StreamClient& operator=(const StreamClient&) = delete;

  Status send(const hoi::v1::Envelope& envelope);
  /// Raw bytes as they go on the wire (tests of malformed input).
  Status send_raw(const std::string& bytes);
  /// The next envelope within `timeout_s`: true, or false on timeout. A closed connection
  /// is unavailable, undecodable bytes data_loss.
  Result<bool> receive(hoi::v1::Envelope* out, double timeout_s);
  /// Sends Hello and waits for Welcome; an Error reply becomes a Status with its message.
  Result<hoi::v1::Welcome> hello(const hoi::v1::Hello& hello, double timeout_s = 5.0);
  void close();
  /// Ends our side (TCP half-close), reads until the daemon closes (or the timeout), so
  /// nothing we sent is lost to a reset.
  void close_gracefully(double timeout_s = 2.0);
  bool websocket() const;

 private:
  StreamClient();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hoi::stream
