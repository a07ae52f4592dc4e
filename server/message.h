#pragma once
/// \file
/// An outbound message serialized once and shared by every connection it goes to: the bytes
/// hold the TCP size prefix followed by the Envelope, so TCP sends all of them and WebSocket
/// the part after the prefix.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "hoi/v1/stream.pb.h"

namespace hoi::srv {

struct OutMessage {
  std::string bytes;
  std::size_t prefix = 0;  ///< length of the varint size prefix
  bool is_pose = false;    ///< counted as hoi_drops_total{reason="subscriber_queue"} when dropped
  bool droppable = false;  ///< poses, echoes and non-fatal errors may drop from a full queue; the rest never

  std::string_view framed() const { return bytes; }
  std::string_view envelope() const { return std::string_view(bytes).substr(prefix); }
};
using OutMessagePtr = std::shared_ptr<const OutMessage>;

/// Serializes `envelope` (with its size prefix).
OutMessagePtr make_message(const hoi::v1::Envelope& envelope, bool droppable = false, bool is_pose = false);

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
