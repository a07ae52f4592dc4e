#pragma once
/// \file
/// Length-delimited framing of Envelopes on byte streams (TCP, recordings): each message is
/// preceded by its size as a base-128 varint, as protobuf's writeDelimitedTo does, so any
/// protobuf library can speak it. The decoder is incremental (bytes arrive in arbitrary
/// pieces) and checks the announced size against a limit before anything is allocated for
/// the message.
///
/// Thread safety: one DelimitedReader per stream.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace google::protobuf {
class MessageLite;
}

namespace hoi::wire {

/// Appends `message`'s size varint and its bytes to `out`. Returns false if it does not
/// serialize (never for our messages with all fields set).
bool append_delimited(const google::protobuf::MessageLite& message, std::string* out);

/// Appends `value` as a base-128 varint.
void append_varint(std::uint64_t value, std::string* out);

/// Incremental decoder of size-prefixed messages from a byte stream.
class DelimitedReader {
 public:
  /// `max_message_bytes`: a size prefix above it is an error (resource_exhausted) before any
  /// of the message is buffered.
  explicit DelimitedReader(std::size_t max_message_bytes) : max_(max_message_bytes) {}

  /// Appends received bytes. Call next() until it returns an empty view.
  void feed(std::string_view bytes) { buffer_.append(bytes.data(), bytes.size()); }

  /// True and the next complete message's bytes in `message` (valid until the next feed or
  /// next call; a message may be empty), or false when more bytes are needed. A malformed
  /// varint (over 10 bytes) is invalid_argument and a size over the limit
  /// resource_exhausted; after an error the stream is unusable.
  Result<bool> next(std::string_view* message);

  /// Bytes buffered but not yet returned.
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  std::size_t max_;
  std::string buffer_;
  std::size_t start_ = 0;  // first unread byte of buffer_
  bool failed_ = false;
};

}  // namespace hoi::wire
