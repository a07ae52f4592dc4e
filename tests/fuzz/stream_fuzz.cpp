// Fuzz target: everything the daemon decodes from a client's TCP or WebSocket bytes. The
// bytes are cut into pieces (sizes taken from the input itself) and fed to the delimited
// reader; each message is parsed as an Envelope and, as the daemon does, Hellos go through
// the version check and skeleton decoding and frames through frame validation against the
// decoded skeleton (or SMPL-22). Nothing may crash, and what is accepted must be sane.
#include <google/protobuf/stubs/logging.h>

#include <cmath>
#include <string_view>

#include "core/body/joint_map.h"
#include "protocol/codec.h"
#include "protocol/framing.h"
#include "protocol/recording.h"
#include "tests/fuzz/fuzz_driver.h"

namespace {

// Invalid UTF-8 in string fields makes protobuf log a line per message; the daemon routes
// those to its debug log, the fuzzer drops them.
const bool kQuiet = [] {
  google::protobuf::SetLogHandler(nullptr);
  return true;
}();

void check_envelope(const hoi::v1::Envelope& e, hoi::body::Skeleton* skeleton,
                    hoi::body::Pose* pose) {
  if (e.has_hello()) {
    (void)hoi::wire::check_version(e.hello());
    (void)hoi::wire::valid_name(e.hello().performer());
    auto s = hoi::wire::decode_skeleton(e.hello().skeleton());
    if (s.ok()) {
      if (s->num_joints() < 1 || s->num_joints() > hoi::wire::kMaxJoints) __builtin_trap();
      *skeleton = *s;
      *pose = hoi::body::Pose::rest(*skeleton);
    }
  }
  if (e.has_frame() && e.frame().has_source_object_pose()) {
    hoi::Vec3 t;
    Eigen::Quaterniond q;
    if (hoi::wire::decode_object_pose(e.frame().source_object_pose(), &t, &q).ok()) {
      if (!t.allFinite() || t.norm() > 1000.0 || std::abs(q.norm() - 1.0) > 1e-9) __builtin_trap();
    }
  }
  if (e.has_frame()) {
    if (hoi::wire::decode_frame(e.frame(), skeleton->num_joints(), pose).ok()) {
      for (const auto& q : pose->local_rotations) {
        if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-6) __builtin_trap();
      }
      if (!pose->root_position.allFinite()) __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  hoi::body::Skeleton skeleton = hoi::body::smpl_skeleton();
  hoi::body::Pose pose = hoi::body::Pose::rest(skeleton);
  // TCP: delimited stream, fed in pieces.
  hoi::wire::DelimitedReader reader(4096);
  std::size_t at = 0, piece = 1;
  hoi::v1::Envelope e;
  while (at < bytes.size()) {
    const std::size_t n = std::min(piece, bytes.size() - at);
    reader.feed(bytes.substr(at, n));
    at += n;
    piece = 1 + (static_cast<unsigned char>(bytes[at - 1]) % 64);
    for (;;) {
      std::string_view msg;
      auto got = reader.next(&msg);
      if (!got.ok() || !*got) break;
      if (msg.size() > 4096) __builtin_trap();  // the limit holds
      if (e.ParseFromArray(msg.data(), static_cast<int>(msg.size())))
        check_envelope(e, &skeleton, &pose);
    }
    if (reader.buffered() > 4096 + 10 + 64) __builtin_trap();  // never buffers past the limit
  }
  // UDP / WebSocket: the whole input as one Envelope.
  if (e.ParseFromArray(data, static_cast<int>(size))) check_envelope(e, &skeleton, &pose);
  // Recordings.
  (void)hoi::wire::parse_recording(std::string(hoi::wire::kRecordingMagic) + std::string(bytes));
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  std::vector<std::string> seeds;
  const hoi::body::Skeleton s = hoi::body::smpl_skeleton();
  hoi::v1::Envelope hello;
  hello.mutable_hello()->mutable_version()->set_major(1);
  hello.mutable_hello()->set_role(hoi::v1::ROLE_RIG);
  hello.mutable_hello()->set_performer("alice");
  hoi::wire::encode_skeleton(s, "smpl", hello.mutable_hello()->mutable_skeleton());
  hoi::v1::Envelope frame;
  hoi::body::Pose p = hoi::body::Pose::rest(s);
  p.root_position = hoi::Vec3(0, 0.9, 0);
  hoi::wire::encode_frame(p, frame.mutable_frame());
  frame.mutable_frame()->set_sequence(7);
  frame.set_session_token(std::string(16, 'k'));
  hoi::v1::Envelope sub;
  sub.mutable_subscribe()->add_performers("alice");
  std::string stream;
  hoi::wire::append_delimited(hello, &stream);
  hoi::wire::append_delimited(frame, &stream);
  hoi::wire::append_delimited(sub, &stream);
  seeds.push_back(stream);
  seeds.push_back(frame.SerializeAsString());
  seeds.push_back(hello.SerializeAsString());
  // The same frame with packed rotations (6 bytes a joint), alone and after the hello.
  hoi::v1::Envelope packed = frame;
  if (!hoi::wire::pack_frame_rotations(packed.mutable_frame())) __builtin_trap();
  hoi::wire::encode_object_pose(hoi::Vec3(0.1, 0.8, 0.0),
                                Eigen::Quaterniond(Eigen::AngleAxisd(0.3, hoi::Vec3::UnitX())),
                                packed.mutable_frame()->mutable_source_object_pose());
  seeds.push_back(packed.SerializeAsString());
  std::string packed_stream;
  hoi::wire::append_delimited(hello, &packed_stream);
  hoi::wire::append_delimited(packed, &packed_stream);
  seeds.push_back(packed_stream);
  return seeds;
}
