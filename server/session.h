#pragma once
/// \file
/// The protocol side of one client connection (README "Protocol"), shared by the TCP and the
/// WebSocket transports: Hello/Welcome, a rig's frames, a subscriber's Subscribe, heartbeats,
/// Errors; the bounded outbound queue; the idle timeout; the orderly close.
///
/// Threading: everything but deliver() runs on the connection's strand. deliver() is called
/// by workers; it only touches the queue under its mutex and posts a write to the strand.

#include <google/protobuf/arena.h>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "server/context.h"
#include "server/message.h"

namespace hoi::srv {

/// Which roles a listener accepts.
enum class Accept : std::uint8_t { kRig, kSubscriber, kAny };

class Session : public PoseSink, public std::enable_shared_from_this<Session> {
 public:
  Session(ServerContext* ctx, Accept accept, std::string peer,
          const boost::asio::any_io_executor& strand, const char* transport);
  ~Session() override;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Starts reading (and registers the session). `refuse`: the listener is over its
  /// connection limit; the session sends a fatal Error and closes.
  void start(bool refuse = false);
  /// Shutdown: a fatal UNAVAILABLE Error, then close once it is written.
  void notify_shutdown();

  void deliver(const OutMessagePtr& message) override;
  bool wants(std::string_view performer) const override;

  std::uint64_t id() const { return id_; }
  /// Outbound messages and bytes queued right now (for /metrics).
  std::pair<std::size_t, std::size_t> queued() const;
  const boost::asio::any_io_executor& strand() const { return strand_; }
  /// Occupies one of the listener's connection slots for the session's life.
  void adopt_slot(std::unique_ptr<ConnectionSlot> slot) { slot_ = std::move(slot); }

 protected:
  /// Transport hooks, all on the strand.
  virtual void start_reading() = 0;
  /// Writes `batch` (non-empty); calls on_written() when done.
  virtual void write(const std::vector<OutMessagePtr>& batch) = 0;
  virtual void close_transport() = 0;

  /// One received Envelope's bytes. Returns false when the session is closing.
  bool on_message(std::string_view bytes);
  void on_written(bool ok);
  /// The peer closed or the transport failed.
  void on_transport_closed();
  /// A fatal error detected by the transport (oversized message, bad framing).
  void fail(hoi::v1::Error::Code code, const std::string& message, bool fatal);

  ServerContext* ctx_;
  boost::asio::any_io_executor strand_;
  std::string peer_;
  const char* transport_;

 private:
  enum class State : std::uint8_t {
    kHello,
    kAttaching,
    kRig,
    kAwaitSubscribe,
    kSubscriber,
    kClosing,
    kClosed
  };
  void handle_hello(const hoi::v1::Hello& hello);
  void handle_subscribe(const hoi::v1::Subscribe& subscribe);
  /// A Welcome with the version, room and server time (rigs add their session fields).
  hoi::v1::Envelope welcome() const;
  void finish_attach(Result<std::shared_ptr<Performer>> performer, bool resumed,
                     const std::string& client);
  void send(const OutMessagePtr& message);
  void send_error(hoi::v1::Error::Code code, const std::string& message, bool fatal);
  void pump();
  void on_overflow();
  void arm_idle_timer();
  void finish();

  Accept accept_;
  std::uint64_t id_;
  State state_ = State::kHello;
  static constexpr std::size_t kArenaBlockBytes = 16 * 1024;
  std::unique_ptr<char[]> arena_block_;             // the arena's first block, ours
  std::unique_ptr<google::protobuf::Arena> arena_;  // received messages, reset per message

  // Rig.
  std::shared_ptr<Performer> performer_;
  SessionToken token_{};
  bool has_token_ = false;
  // Subscriber.
  std::set<std::string, std::less<>> filter_;  // empty: all
  bool all_performers_ = true;
  bool sink_added_ = false;

  // Outbound queue.
  mutable std::mutex qmu_;
  std::vector<OutMessagePtr> queue_;  // swapped with batch_ by pump(): both keep their capacity
  std::size_t queued_poses_ = 0;
  std::size_t queued_bytes_ = 0;
  bool overflowed_ = false;
  /// Bytes of never-dropped messages a peer may leave unread before it is disconnected.
  static constexpr std::size_t kMaxQueuedBytes = 8u << 20;
  std::size_t max_poses_;
  bool writing_ = false;
  bool close_after_write_ = false;
  bool closed_ = false;
  std::vector<OutMessagePtr> batch_;

  boost::asio::steady_timer idle_timer_;
  boost::asio::steady_timer close_timer_;
  std::int64_t last_read_us_;
  bool registered_ = false;
  std::unique_ptr<ConnectionSlot> slot_;
};

}  // namespace hoi::srv
