// The stream protocol's codecs: framing, skeleton and frame conversion, recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/body/joint_map.h"
#include "protocol/codec.h"
#include "protocol/framing.h"
#include "protocol/host_port.h"
#include "protocol/recording.h"

namespace hoi::wire {
namespace {

hoi::v1::Envelope heartbeat(std::int64_t t) {
  hoi::v1::Envelope e;
  e.mutable_heartbeat()->set_time_us(t);
  return e;
}

// One HOST:PORT parser for listeners (port 0: the kernel picks) and clients (1-65535).
TEST(HostPort, ParsesNamesV4AndBracketedV6) {
  const auto v4 = parse_host_port("127.0.0.1:7400", PortZero::kRefused);
  ASSERT_TRUE(v4.ok());
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, 7400);
  EXPECT_EQ(v4->to_string(), "127.0.0.1:7400");
  const auto v6 = parse_host_port("[::1]:9001", PortZero::kRefused);
  ASSERT_TRUE(v6.ok());
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->to_string(), "[::1]:9001");
  EXPECT_EQ(parse_host_port("localhost:65535", PortZero::kRefused)->port, 65535);
  EXPECT_EQ(parse_host_port("0.0.0.0:0", PortZero::kAllowed)->port, 0);
  EXPECT_EQ(parse_host_port("[::]:0", PortZero::kAllowed)->host, "::");
}

TEST(HostPort, RefusesWhatIsNotHostPort) {
  for (const char* bad :
       {"", ":7400", "host", "host:", "host:x", "host:74a", "host:-1", "host:65536", "host: 80",
        "::1:7400", "[::1]7400", "[::1:7400", "[]:7400", "[localhost]:7400", "a:b:c"}) {
    const auto r = parse_host_port(bad, PortZero::kAllowed);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.status().message().find("HOST:PORT"), std::string::npos) << r.status().message();
    }
  }
  EXPECT_FALSE(parse_host_port("127.0.0.1:0", PortZero::kRefused).ok());
  EXPECT_NE(parse_host_port("127.0.0.1:0", PortZero::kRefused).status().message().find("1..65535"),
            std::string::npos);
}

TEST(Framing, RoundTripInArbitraryPieces) {
  std::mt19937 rng(7);
  std::string stream;
  std::vector<hoi::v1::Envelope> sent;
  for (int i = 0; i < 200; ++i) {
    hoi::v1::Envelope e;
    if (i % 3 == 0) {
      e = heartbeat(i * 1000003LL);
    } else if (i % 3 == 1) {
      e.mutable_error()->set_message(std::string(static_cast<std::size_t>(rng() % 3000), 'x'));
    }  // else: an empty Envelope (size 0)
    ASSERT_TRUE(append_delimited(e, &stream));
    sent.push_back(e);
  }
  DelimitedReader reader(1 << 20);
  std::size_t at = 0, got = 0;
  while (at < stream.size()) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 700, stream.size() - at);
    reader.feed(std::string_view(stream).substr(at, n));
    at += n;
    for (;;) {
      std::string_view msg;
      auto r = reader.next(&msg);
      ASSERT_TRUE(r.ok()) << r.status().to_string();
      if (!*r) break;
      hoi::v1::Envelope e;
      ASSERT_TRUE(e.ParseFromArray(msg.data(), static_cast<int>(msg.size())));
      ASSERT_LT(got, sent.size());
      EXPECT_EQ(e.SerializeAsString(), sent[got].SerializeAsString()) << "message " << got;
      ++got;
    }
  }
  EXPECT_EQ(got, sent.size());
  EXPECT_EQ(reader.buffered(), 0u);
}

TEST(Framing, OversizedPrefixRefusedBeforeTheBodyArrives) {
  // 2 GB announced: refused from the prefix alone.
  std::string prefix;
  append_varint(2'000'000'000ull, &prefix);
  DelimitedReader reader(65536);
  reader.feed(prefix);
  std::string_view msg;
  auto r = reader.next(&msg);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  // The stream stays failed.
  reader.feed("abc");
  EXPECT_FALSE(reader.next(&msg).ok());
}

TEST(Framing, PartialPrefixOfAHugeSizeIsRefusedEarly) {
  // The first 5 bytes of a 10-byte varint already exceed the limit.
  std::string prefix(5, static_cast<char>(0xFF));
  DelimitedReader reader(65536);
  reader.feed(prefix);
  std::string_view msg;
  auto r = reader.next(&msg);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
}

TEST(Framing, OverlongVarintIsMalformed) {
  DelimitedReader reader(std::numeric_limits<std::size_t>::max());
  reader.feed(std::string(11, static_cast<char>(0x80)));
  std::string_view msg;
  auto r = reader.next(&msg);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(Framing, TruncatedMessageWaitsForMore) {
  std::string stream;
  append_delimited(heartbeat(42), &stream);
  DelimitedReader reader(1024);
  reader.feed(std::string_view(stream).substr(0, stream.size() - 1));
  std::string_view msg;
  auto r = reader.next(&msg);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(*r);
  reader.feed(std::string_view(stream).substr(stream.size() - 1));
  r = reader.next(&msg);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(*r);
}

TEST(Codec, SkeletonRoundTrip) {
  const body::Skeleton s = body::smpl_skeleton(1.8);
  hoi::v1::SkeletonDefinition def;
  encode_skeleton(s, "smpl", &def);
  EXPECT_EQ(def.joint_map(), "smpl");
  auto back = decode_skeleton(def);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->num_joints(), s.num_joints());
  for (int j = 0; j < s.num_joints(); ++j) {
    EXPECT_EQ(back->name(j), s.name(j));
    EXPECT_EQ(back->parent(j), s.parent(j));
    EXPECT_LT((back->offset(j) - s.offset(j)).norm(), 1e-6);  // float precision
  }
}

TEST(Codec, BadSkeletonsAreRefusedWithAReason) {
  hoi::v1::SkeletonDefinition good;
  encode_skeleton(body::smpl_skeleton(), "smpl", &good);
  struct Case {
    const char* what;
    std::function<void(hoi::v1::SkeletonDefinition*)> mutate;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"empty", [](auto* d) { d->Clear(); }, "no joints"},
      {"short parents", [](auto* d) { d->mutable_parents()->RemoveLast(); }, "disagree"},
      {"short offsets", [](auto* d) { d->mutable_offsets_m()->RemoveLast(); }, "disagree"},
      {"root with parent", [](auto* d) { d->set_parents(0, 0); }, "topological"},
      {"forward parent", [](auto* d) { d->set_parents(3, 7); }, "topological"},
      {"duplicate name", [](auto* d) { d->set_names(2, d->names(1)); }, "twice"},
      {"empty name", [](auto* d) { d->set_names(4, ""); }, "empty"},
      {"NaN offset", [](auto* d) { d->set_offsets_m(5, std::numeric_limits<float>::quiet_NaN()); },
       "non-finite"},
      {"huge offset", [](auto* d) { d->set_offsets_m(5, 1e6f); }, "absurd"},
  };
  for (const Case& c : cases) {
    hoi::v1::SkeletonDefinition d = good;
    c.mutate(&d);
    auto r = decode_skeleton(d);
    ASSERT_FALSE(r.ok()) << c.what;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos)
        << c.what << ": " << r.status().message();
  }
  hoi::v1::SkeletonDefinition big;
  for (int j = 0; j < kMaxJoints + 1; ++j) {
    big.add_names("j" + std::to_string(j));
    big.add_parents(j - 1);
    for (int k = 0; k < 3; ++k) big.add_offsets_m(0.1f);
  }
  EXPECT_FALSE(decode_skeleton(big).ok());
}

TEST(Codec, FrameRoundTripAndValidation) {
  const body::Skeleton s = body::smpl_skeleton();
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  body::Pose pose = body::Pose::rest(s);
  pose.root_position = Vec3(0.1, 0.9, -0.3);
  for (auto& q : pose.local_rotations)
    q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  hoi::v1::SkeletonFrame f;
  encode_frame(pose, &f);
  body::Pose back = body::Pose::rest(s);
  ASSERT_TRUE(decode_frame(f, s.num_joints(), &back).ok());
  EXPECT_LT((back.root_position - pose.root_position).norm(), 1e-6);
  for (std::size_t j = 0; j < pose.local_rotations.size(); ++j) {
    EXPECT_LT(back.local_rotations[j].angularDistance(pose.local_rotations[j]), 1e-5);
  }
  const body::Pose before = back;
  auto refused = [&](const hoi::v1::SkeletonFrame& bad, const char* what) {
    const Status st = decode_frame(bad, s.num_joints(), &back);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << what;
    // A refused frame leaves the pose untouched.
    EXPECT_EQ(back.root_position, before.root_position) << what;
    for (std::size_t j = 0; j < back.local_rotations.size(); ++j) {
      EXPECT_EQ(back.local_rotations[j].coeffs(), before.local_rotations[j].coeffs()) << what;
    }
  };
  hoi::v1::SkeletonFrame bad = f;
  bad.mutable_local_rotations()->RemoveLast();
  refused(bad, "short rotations");
  bad = f;
  bad.add_local_rotations(0);
  refused(bad, "long rotations");
  bad = f;
  bad.set_local_rotations(17, std::numeric_limits<float>::quiet_NaN());
  refused(bad, "NaN rotation");
  bad = f;
  for (int k = 0; k < 4; ++k) bad.set_local_rotations(40 + k, 0.0f);
  refused(bad, "zero quaternion");
  bad = f;
  bad.set_local_rotations(86, 5.0f);
  refused(bad, "far from unit");
  bad = f;
  bad.set_root_position_m(1, std::numeric_limits<float>::infinity());
  refused(bad, "infinite root");
  bad = f;
  bad.clear_root_position_m();
  refused(bad, "no root");
  bad = f;
  bad.set_root_position_m(0, 5000.0f);
  refused(bad, "root 5 km away");
}

TEST(Codec, PackedRotationsRoundTripWithinTwoTenThousandthsOfARadian) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0.0;
  unsigned char buf[kPackedRotationBytes];
  for (int i = 0; i < 20000; ++i) {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    if (i < 8) q = Eigen::Quaterniond(i % 2 ? -1.0 : 1.0, 0, 0, 0);  // identity, both signs
    pack_rotation(q.x(), q.y(), q.z(), q.w(), buf);
    EXPECT_EQ(buf[5] & 0x80, 0);  // bit 47 clear
    Eigen::Quaterniond back;
    ASSERT_TRUE(unpack_rotation(buf, &back));
    EXPECT_NEAR(back.norm(), 1.0, 1e-12);
    worst = std::max(worst, q.angularDistance(back));
  }
  EXPECT_LT(worst, 2e-4);
  // Not normalized, or nothing at all: packed as the rotation it stands for, or the identity.
  Eigen::Quaterniond back;
  pack_rotation(0, 0, 0.5, 0, buf);
  ASSERT_TRUE(unpack_rotation(buf, &back));
  EXPECT_LT(back.angularDistance(Eigen::Quaterniond(0, 0, 0, 1)), 1e-12);
  pack_rotation(0, 0, 0, 0, buf);
  ASSERT_TRUE(unpack_rotation(buf, &back));
  EXPECT_LT(back.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  pack_rotation(std::nan(""), 0, 0, 1, buf);
  ASSERT_TRUE(unpack_rotation(buf, &back));
  EXPECT_LT(back.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  // Words that are no unit quaternion: three components whose squares sum over 1, bit 47 set.
  const unsigned char too_long[kPackedRotationBytes] = {0xff, 0xff, 0xff, 0xff, 0xff, 0x7f};
  EXPECT_FALSE(unpack_rotation(too_long, &back));
  unsigned char high[kPackedRotationBytes];
  pack_rotation(0, 0, 0, 1, high);
  high[5] |= 0x80;
  EXPECT_FALSE(unpack_rotation(high, &back));
}

TEST(Codec, APackedFrameDecodesAsTheFloatOneAndBadOnesAreRefused) {
  const body::Skeleton s = body::smpl_skeleton();
  body::Pose p = body::Pose::rest(s);
  std::mt19937 rng(12);
  std::normal_distribution<double> g(0.0, 0.6);
  for (auto& q : p.local_rotations) {
    q = Eigen::AngleAxisd(g(rng), Vec3(g(rng), g(rng), g(rng)).normalized());
  }
  p.root_position = Vec3(0.2, 0.9, -0.3);
  hoi::v1::SkeletonFrame f;
  encode_frame(p, &f);
  hoi::v1::SkeletonFrame packed = f;
  ASSERT_TRUE(pack_frame_rotations(&packed));
  EXPECT_EQ(packed.local_rotations_size(), 0);
  EXPECT_EQ(packed.packed_rotations().size(), 22 * kPackedRotationBytes);
  EXPECT_LT(packed.ByteSizeLong(), f.ByteSizeLong() / 2);
  body::Pose a = body::Pose::rest(s), b = body::Pose::rest(s);
  ASSERT_TRUE(decode_frame(f, s.num_joints(), &a).ok());
  ASSERT_TRUE(decode_frame(packed, s.num_joints(), &b).ok());
  EXPECT_EQ(a.root_position, b.root_position);
  for (int j = 0; j < s.num_joints(); ++j) {
    EXPECT_LT(a.local_rotations[static_cast<std::size_t>(j)].angularDistance(
                  b.local_rotations[static_cast<std::size_t>(j)]),
              2e-4);
  }
  // Refused, naming the problem, and the pose left as it was.
  const body::Pose before = b;
  hoi::v1::SkeletonFrame both = packed;
  both.add_local_rotations(1.0f);
  EXPECT_NE(decode_frame(both, s.num_joints(), &b).message().find("not both"), std::string::npos);
  hoi::v1::SkeletonFrame short_one = packed;
  short_one.mutable_packed_rotations()->pop_back();
  EXPECT_NE(decode_frame(short_one, s.num_joints(), &b).message().find("bytes"), std::string::npos);
  hoi::v1::SkeletonFrame corrupt = packed;
  (*corrupt.mutable_packed_rotations())[6 * 3 + 5] = static_cast<char>(0xff);
  EXPECT_NE(decode_frame(corrupt, s.num_joints(), &b).message().find("joint 3"), std::string::npos);
  EXPECT_EQ(b.root_position, before.root_position);
  for (int j = 0; j < s.num_joints(); ++j)
    EXPECT_EQ(b.local_rotations[static_cast<std::size_t>(j)].coeffs(),
              before.local_rotations[static_cast<std::size_t>(j)].coeffs());
}

TEST(Codec, ObjectPoseRoundTripAndRefusals) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vec3(0.2, 1, -0.3).normalized()));
  const Vec3 t(0.4, 0.9, -1.2);
  hoi::v1::ObjectPose p;
  encode_object_pose(t, q, &p);
  Vec3 t2;
  Eigen::Quaterniond q2;
  ASSERT_TRUE(decode_object_pose(p, &t2, &q2).ok());
  EXPECT_LT((t2 - t).norm(), 1e-6);
  EXPECT_LT(q2.angularDistance(q), 1e-6);
  // A quaternion twice too long is normalized; the encoder reuses the fields.
  for (int k = 0; k < 4; ++k) p.set_rotation(k, 2.0F * p.rotation(k) / 1.01F);
  ASSERT_TRUE(decode_object_pose(p, &t2, &q2).ok());
  EXPECT_NEAR(q2.norm(), 1.0, 1e-12);
  encode_object_pose(t, q, &p);
  EXPECT_EQ(p.position_m_size(), 3);
  EXPECT_EQ(p.rotation_size(), 4);
  auto refused = [&](const hoi::v1::ObjectPose& bad, const char* what) {
    Vec3 tt(7, 7, 7);
    Eigen::Quaterniond qq(0, 1, 0, 0);
    const Status s = decode_object_pose(bad, &tt, &qq);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << what;
    EXPECT_NE(s.message().find("source_object_pose"), std::string::npos) << s.message();
    EXPECT_EQ(tt, Vec3(7, 7, 7)) << what << ": outputs untouched";
    EXPECT_EQ(qq.x(), 1.0) << what;
  };
  hoi::v1::ObjectPose bad = p;
  bad.mutable_position_m()->RemoveLast();
  refused(bad, "2 position values");
  bad = p;
  bad.add_rotation(0.0F);
  refused(bad, "5 rotation values");
  bad = p;
  bad.set_position_m(1, std::numeric_limits<float>::quiet_NaN());
  refused(bad, "NaN");
  bad = p;
  bad.set_position_m(0, 2000.0F);
  refused(bad, "2 km");
  bad = p;
  for (int k = 0; k < 4; ++k) bad.set_rotation(k, 0.1F);
  refused(bad, "norm 0.2");
  refused(hoi::v1::ObjectPose(), "empty");
}

TEST(Codec, VersionAndNames) {
  hoi::v1::Hello h;
  EXPECT_FALSE(check_version(h).ok());
  h.mutable_version()->set_major(kProtocolMajor);
  h.mutable_version()->set_minor(99);  // minor versions are compatible
  EXPECT_TRUE(check_version(h).ok());
  h.mutable_version()->set_major(kProtocolMajor + 1);
  const Status s = check_version(h);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not supported"), std::string::npos);
  EXPECT_TRUE(valid_name("alice-2.rig_A"));
  EXPECT_FALSE(valid_name(""));
  EXPECT_FALSE(valid_name("a b"));
  EXPECT_FALSE(valid_name(std::string(65, 'a')));
  EXPECT_FALSE(valid_name("caf\xc3\xa9"));
}

TEST(Recording, RoundTripAndRefusals) {
  const std::string path = ::testing::TempDir() + "/protocol_test.hoirec";
  {
    RecordingWriter w;
    ASSERT_TRUE(w.open(path).ok());
    hoi::v1::Envelope hello;
    hello.mutable_hello()->set_performer("p");
    ASSERT_TRUE(w.write(hello).ok());
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(w.write(heartbeat(i)).ok());
    ASSERT_TRUE(w.close().ok());
  }
  auto r = read_recording(path);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->size(), 11u);
  EXPECT_EQ((*r)[0].hello().performer(), "p");
  EXPECT_EQ((*r)[10].heartbeat().time_us(), 9);

  std::string bytes = kRecordingMagic;
  append_delimited(heartbeat(1), &bytes);
  EXPECT_TRUE(parse_recording(bytes).ok());
  EXPECT_FALSE(parse_recording(bytes.substr(0, bytes.size() - 1)).ok());  // truncated
  EXPECT_FALSE(parse_recording("HOIREC9\n").ok());                        // wrong magic
  std::string garbage = kRecordingMagic;
  garbage += std::string("\x03\xff\xff\xff", 4);  // a 3-byte message that does not parse
  EXPECT_FALSE(parse_recording(garbage).ok());
  EXPECT_EQ(read_recording("/nonexistent/x.hoirec").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace hoi::wire
