#include "protocol/framing.h"

#include <google/protobuf/message_lite.h>

namespace hoi::wire {

void append_varint(std::uint64_t value, std::string* out) {
  while (value >= 0x80) {
    out->push_back(static_cast<char>((value & 0x7F) | 0x80));
    value >>= 7;
  }
  out->push_back(static_cast<char>(value));
}

bool append_delimited(const google::protobuf::MessageLite& message, std::string* out) {
  const std::size_t size = message.ByteSizeLong();
  append_varint(size, out);
  const std::size_t at = out->size();
  out->resize(at + size);
  return message.SerializeWithCachedSizesToArray(reinterpret_cast<std::uint8_t*>(
             out->data() + at)) == reinterpret_cast<std::uint8_t*>(out->data() + at + size);
}

Result<bool> DelimitedReader::next(std::string_view* message) {
  if (failed_) return failed_precondition("the stream failed earlier");
  // Compact lazily: keep the buffer's capacity, drop consumed bytes once they dominate.
  if (start_ > 0 && start_ * 2 >= buffer_.size()) {
    buffer_.erase(0, start_);
    start_ = 0;
  }
  std::uint64_t size = 0;
  std::size_t i = start_;
  int shift = 0;
  for (;; ++i, shift += 7) {
    if (i >= buffer_.size()) return false;
    if (shift >= 70) {
      failed_ = true;
      return invalid_argument("malformed size prefix (varint longer than 10 bytes)");
    }
    const auto b = static_cast<std::uint8_t>(buffer_[i]);
    if (shift < 64) size |= static_cast<std::uint64_t>(b & 0x7F) << shift;
    if ((b & 0x80) == 0) break;
    // A prefix already over the limit is refused before the rest of it arrives.
    if (shift >= 28 && size > max_) {
      failed_ = true;
      return Status(StatusCode::kResourceExhausted,
                    "message size prefix exceeds the limit of " + std::to_string(max_) + " bytes");
    }
  }
  if (size > max_) {
    failed_ = true;
    return Status(StatusCode::kResourceExhausted, "message of " + std::to_string(size) +
                                                      " bytes exceeds the limit of " +
                                                      std::to_string(max_) + " bytes");
  }
  const std::size_t body = i + 1;
  if (buffer_.size() - body < size) return false;
  start_ = body + size;
  *message = std::string_view(buffer_.data() + body, size);
  return true;
}

}  // namespace hoi::wire
