#pragma once
/// \file
/// `.hoirec` recordings: the 8 bytes "HOIREC1\n", then Envelopes in the TCP framing
/// (varint size + message). hoi-sub writes the PerformerInfo and AvatarPose envelopes it
/// receives; a rig recording holds a Hello (with the skeleton) then SkeletonFrames. hoi-rig
/// replays either kind of stream that starts with a Hello; hoi-retarget reads both.

#include <cstdio>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "hoi/v1/stream.pb.h"

namespace hoi::wire {

inline constexpr char kRecordingMagic[] = "HOIREC1\n";

class RecordingWriter {
 public:
  RecordingWriter() = default;
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Creates (truncates) `path` and writes the magic.
  Status open(const std::string& path);
  Status write(const hoi::v1::Envelope& envelope);
  /// Flushes and closes; reports a write error that happened on the way.
  Status close();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::string buffer_;
};

/// A motion held by a recording: the skeleton and its frames in order.
struct RecordedMotion {
  hoi::v1::SkeletonDefinition skeleton;
  std::vector<hoi::v1::SkeletonFrame> frames;  ///< capture times as recorded
  double frame_time_s = 1.0 / 60.0;            ///< mean capture interval (1/60 if unknown)
};
/// Extracts one performer's motion from a rig recording (a Hello, then SkeletonFrames) or a
/// subscriber recording (PerformerInfo, then AvatarPoses, whose poses become frames).
/// `performer` may be empty when the recording holds one performer.
Result<RecordedMotion> recorded_motion(const std::vector<hoi::v1::Envelope>& envelopes,
                                       const std::string& performer);

/// Reads every envelope of a recording. Refuses a wrong magic, a truncated or oversized
/// message (limit 1 MiB) and undecodable bytes, naming the offset.
Result<std::vector<hoi::v1::Envelope>> read_recording(const std::string& path);
/// The same, from bytes in memory.
Result<std::vector<hoi::v1::Envelope>> parse_recording(std::string_view bytes);

}  // namespace hoi::wire
