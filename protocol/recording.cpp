#include "protocol/recording.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/errno_text.h"
#include "protocol/framing.h"

namespace hoi::wire {

namespace {
constexpr std::size_t kMagicBytes = sizeof(kRecordingMagic) - 1;
constexpr std::size_t kMaxRecordedMessage = 1 << 20;
}  // namespace

RecordingWriter::~RecordingWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Status RecordingWriter::open(const std::string& path) {
  if (file_ != nullptr) return failed_precondition("recording already open");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr)
    return Status(StatusCode::kUnavailable, "cannot create " + path + ": " + errno_text(errno));
  path_ = path;
  if (std::fwrite(kRecordingMagic, 1, kMagicBytes, file_) != kMagicBytes) {
    return Status(StatusCode::kUnavailable, "cannot write " + path);
  }
  return Status();
}

Status RecordingWriter::write(const hoi::v1::Envelope& envelope) {
  if (file_ == nullptr) return failed_precondition("recording not open");
  buffer_.clear();
  append_delimited(envelope, &buffer_);
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    return Status(StatusCode::kUnavailable, "cannot write " + path_ + ": " + errno_text(errno));
  }
  return Status();
}

Status RecordingWriter::close() {
  if (file_ == nullptr) return Status();
  const bool bad = std::ferror(file_) != 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (bad || !closed) return Status(StatusCode::kUnavailable, "writing " + path_ + " failed");
  return Status();
}

Result<std::vector<hoi::v1::Envelope>> parse_recording(std::string_view bytes) {
  if (bytes.size() < kMagicBytes ||
      bytes.substr(0, kMagicBytes) != std::string_view(kRecordingMagic, kMagicBytes)) {
    return invalid_argument("not a .hoirec recording (wrong magic)");
  }
  DelimitedReader reader(kMaxRecordedMessage);
  reader.feed(bytes.substr(kMagicBytes));
  std::vector<hoi::v1::Envelope> out;
  for (;;) {
    const std::size_t offset = bytes.size() - reader.buffered();
    std::string_view msg;
    auto got = reader.next(&msg);
    if (!got.ok())
      return invalid_argument("recording, byte " + std::to_string(offset) + ": " +
                              got.status().message());
    if (!*got) {
      if (reader.buffered() == 0) break;
      return invalid_argument("recording is truncated at byte " + std::to_string(offset));
    }
    hoi::v1::Envelope e;
    if (!e.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) {
      return invalid_argument("recording, byte " + std::to_string(offset) +
                              ": undecodable envelope");
    }
    out.push_back(std::move(e));
  }
  return out;
}

Result<RecordedMotion> recorded_motion(const std::vector<hoi::v1::Envelope>& envelopes,
                                       const std::string& performer) {
  RecordedMotion m;
  std::string who = performer;
  if (who.empty()) {
    for (const auto& e : envelopes) {
      const std::string* name = e.has_hello()            ? &e.hello().performer()
                                : e.has_performer_info() ? &e.performer_info().performer()
                                                         : nullptr;
      if (name == nullptr) continue;
      if (!who.empty() && *name != who) {
        return invalid_argument("the recording holds several performers ('" + who + "', '" + *name +
                                "'); name one");
      }
      who = *name;
    }
  }
  bool have_skeleton = false;
  for (const auto& e : envelopes) {
    if (e.has_hello() && e.hello().performer() == who) {
      m.skeleton = e.hello().skeleton();
      have_skeleton = true;
    } else if (e.has_performer_info() && e.performer_info().performer() == who &&
               e.performer_info().active()) {
      m.skeleton = e.performer_info().skeleton();
      have_skeleton = true;
    } else if (e.has_frame() && have_skeleton) {
      m.frames.push_back(e.frame());
    } else if (e.has_pose() && e.pose().performer() == who && have_skeleton) {
      hoi::v1::SkeletonFrame f;
      f.set_sequence(e.pose().source_sequence());
      f.set_capture_time_us(e.pose().capture_time_us());
      *f.mutable_root_position_m() = e.pose().root_position_m();
      *f.mutable_local_rotations() = e.pose().local_rotations();
      m.frames.push_back(std::move(f));
    }
  }
  if (!have_skeleton)
    return invalid_argument("the recording has no skeleton (Hello or PerformerInfo) for '" + who +
                            "'");
  if (m.frames.empty()) return invalid_argument("the recording has no frames for '" + who + "'");
  const std::int64_t span = m.frames.back().capture_time_us() - m.frames.front().capture_time_us();
  if (m.frames.size() > 1 && span > 0) {
    m.frame_time_s = static_cast<double>(span) * 1e-6 / static_cast<double>(m.frames.size() - 1);
  }
  return m;
}

Result<std::vector<hoi::v1::Envelope>> read_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("recording " + path + " does not exist or cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = parse_recording(ss.str());
  if (!r.ok()) return invalid_argument(path + ": " + r.status().message());
  return r;
}

}  // namespace hoi::wire
