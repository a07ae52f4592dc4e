#pragma once
/// \file
/// An outbound message serialized once and shared by every connection it goes to: the bytes
/// hold the TCP size prefix followed by the Envelope, so TCP sends all of them and WebSocket
/// the part after the prefix.
///
/// Messages are reference-counted (an intrusive count) and recycled: when the last reference
/// goes, the message returns to a process-wide free list with its buffer's capacity kept, so
/// publishing a pose allocates nothing once the pool holds as many messages as are in flight
/// (a std::shared_ptr cost two heap allocations per pose: control block and buffer). The
/// count's release is acq_rel and the free list is under a mutex, so a recycled buffer is
/// only rewritten after every reader's last use of it.

#include <atomic>
#include <boost/smart_ptr/intrusive_ptr.hpp>
#include <cstddef>
#include <string>
#include <string_view>

#include "hoi/v1/stream.pb.h"

namespace hoi::srv {

class OutMessage {
 public:
  std::string bytes;
  std::size_t prefix = 0;  ///< length of the varint size prefix
  bool is_pose = false;    ///< counted as hoi_drops_total{reason="subscriber_queue"} when dropped
  bool droppable =
      false;  ///< poses, echoes and non-fatal errors may drop from a full queue; the rest never

  std::string_view framed() const { return bytes; }
  std::string_view envelope() const { return std::string_view(bytes).substr(prefix); }

 private:
  friend void intrusive_ptr_add_ref(const OutMessage* m) noexcept;
  friend void intrusive_ptr_release(const OutMessage* m) noexcept;
  mutable std::atomic<int> refs_{0};
};
using OutMessagePtr = boost::intrusive_ptr<const OutMessage>;

/// Serializes `envelope` (with its size prefix) into a recycled message.
OutMessagePtr make_message(const hoi::v1::Envelope& envelope, bool droppable = false,
                           bool is_pose = false);

/// The recycling pool's state, for tests: messages ever allocated (grows only while more
/// messages are in flight than the pool has held).
struct MessagePoolStats {
  std::size_t allocated = 0;
};
MessagePoolStats message_pool_stats();

/// Something that receives room messages: a subscriber connection.
class PoseSink {
 public:
  virtual ~PoseSink() = default;
  /// Called from worker threads; must not block. A full queue drops its oldest pose.
  virtual void deliver(const OutMessagePtr& message) = 0;
  /// Whether this subscriber receives `performer` (its Subscribe filter).
  virtual bool wants(std::string_view performer) const = 0;
};

}  // namespace hoi::srv
