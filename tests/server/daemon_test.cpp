// Integration tests: the real hoi-serverd over loopback, with our stream client, hoi-rig and
// hoi-sub. Ports are chosen by the kernel and read from --ready-file; waits are on events or
// metrics with deadlines, never on fixed sleeps.
#include <gtest/gtest.h>
#include <signal.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "clients/stream/stream_client.h"
#include "core/assets/sit_motion.h"
#include "core/body/bvh.h"
#include "core/body/joint_map.h"
#include "protocol/codec.h"
#include "protocol/framing.h"
#include "protocol/recording.h"
#include "server/config.h"
#include "server/pair_runtime.h"
#include "tests/server/daemon_harness.h"
#include "tests/server/stream_helpers.h"

namespace hoi::test {
namespace {

// In-process reference: the daemon's own pair setup and retargeter on the same float frames.
std::vector<hoi::v1::AvatarPose> offline_poses(const Motion& m, std::size_t frames) {
  srv::RoomConfig room;
  srv::ObjectConfig obj;
  obj.id = "local_chair";
  room.objects.push_back(obj);
  srv::PairConfig pc;
  pc.id = "chairs";
  pc.map = test_assets().map;
  pc.target_object = "local_chair";
  auto pair = srv::PairRuntime::load(pc, room);
  EXPECT_TRUE(pair.ok());
  auto skeleton = wire::decode_skeleton(m.skeleton);
  auto roles = body::make_smpl_joint_map(*skeleton, "auto");
  auto rt = retarget::Retargeter::create(*skeleton, retarget::smpl_roles(*roles), (*pair)->map,
                                         (*pair)->options);
  EXPECT_TRUE(rt.ok());
  std::vector<hoi::v1::AvatarPose> out;
  body::Pose person = body::Pose::rest(*skeleton), avatar;
  body::FkState fk;
  fk.resize(skeleton->num_joints());
  for (std::size_t i = 0; i < frames; ++i) {
    EXPECT_TRUE(
        wire::decode_frame(m.frames[i % m.frames.size()], skeleton->num_joints(), &person).ok());
    retarget::FrameStats st;
    EXPECT_TRUE((*rt)->step(person, &avatar, &st).ok());
    hoi::v1::AvatarPose p;
    wire::encode_pose_arrays(avatar, p.mutable_root_position_m(), p.mutable_local_rotations());
    body::forward_kinematics(*skeleton, avatar, &fk);
    for (const Vec3& x : fk.positions) {
      for (int k = 0; k < 3; ++k) p.add_joint_positions_m(static_cast<float>(x[k]));
    }
    p.set_contact_roles(st.contacts);
    out.push_back(p);
  }
  return out;
}

void expect_same_pose(const hoi::v1::AvatarPose& got, const hoi::v1::AvatarPose& want,
                      std::size_t i) {
  ASSERT_EQ(got.local_rotations_size(), want.local_rotations_size());
  ASSERT_EQ(got.joint_positions_m_size(), want.joint_positions_m_size());
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got.root_position_m(k), want.root_position_m(k), 1e-6) << "frame " << i;
  for (int k = 0; k < got.local_rotations_size(); ++k) {
    EXPECT_NEAR(got.local_rotations(k), want.local_rotations(k), 1e-6)
        << "frame " << i << " value " << k;
  }
  for (int k = 0; k < got.joint_positions_m_size(); ++k) {
    EXPECT_NEAR(got.joint_positions_m(k), want.joint_positions_m(k), 1e-6) << "frame " << i;
  }
  EXPECT_EQ(got.contact_roles(), want.contact_roles()) << "frame " << i;
}

std::vector<hoi::v1::AvatarPose> poses_of(const std::string& recording,
                                          const std::string& performer) {
  auto envs = wire::read_recording(recording);
  EXPECT_TRUE(envs.ok()) << envs.status().to_string();
  std::vector<hoi::v1::AvatarPose> out;
  if (!envs.ok()) return out;
  for (const auto& e : *envs) {
    if (e.has_pose() && e.pose().performer() == performer) out.push_back(e.pose());
  }
  return out;
}

// hoi-rig and hoi-sub, over TCP, UDP and WebSocket: every pose arrives, in order, and equals
// what the retargeter computes offline for the same frames.
TEST(Daemon, RigToSubscribersOverTcpUdpWebSocketMatchesOffline) {
  auto d = Daemon::start("e2e", pair_yaml(/*latest_frame_wins=*/false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::size_t n = sit_motion().frames.size();
  const std::string dir = (*d)->dir();
  const std::string count = std::to_string(2 * n);
  srv::ChildProcess sub_tcp =
      spawn_process({HOI_SUB_BIN, "--server", (*d)->endpoint("subscribe_tcp"), "--count", count,
                     "--record", dir + "/tcp.hoirec", "--duration", "60"},
                    dir + "/sub_tcp.log");
  srv::ChildProcess sub_ws =
      spawn_process({HOI_SUB_BIN, "--server", "ws://" + (*d)->endpoint("http") + "/v1/stream",
                     "--count", count, "--record", dir + "/ws.hoirec", "--duration", "60"},
                    dir + "/sub_ws.log");
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 2)) << (*d)->log();
  EXPECT_EQ(run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion",
                         test_assets().sit_bvh, "--performer", "alice", "--rate", "240"},
                        120, dir + "/rig.log"),
            0);
  EXPECT_EQ(run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion",
                         test_assets().sit_bvh, "--performer", "bob", "--udp", "--rate", "120"},
                        120, dir + "/rig_udp.log"),
            0);
  EXPECT_EQ(wait_process(sub_tcp, 90), 0);
  EXPECT_EQ(wait_process(sub_ws, 90), 0);
  const auto want = offline_poses(sit_motion(), n);
  for (const char* rec : {"/tcp.hoirec", "/ws.hoirec"}) {
    for (const char* performer : {"alice", "bob"}) {
      const auto got = poses_of(dir + rec, performer);
      ASSERT_EQ(got.size(), n) << rec << " " << performer;
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(got[i].source_sequence(), i + 1);
        EXPECT_LE(got[i].server_receive_time_us(), got[i].server_send_time_us());
        expect_same_pose(got[i], want[i], i);
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
  EXPECT_EQ((*d)->metric("hoi_frames_solved_total"), static_cast<double>(2 * n));
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// The sit-down on SMPL-22 with `extra` more joints (finger-like chains of four under each wrist),
// as a BVH: a full-body rig with fingers, as capture apps send.
std::string big_rig_bvh(const std::string& dir, int extra) {
  const body::Motion sit = assets::make_sit_down_motion();
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  for (int j = 0; j < sit.skeleton.num_joints(); ++j) {
    names.push_back(sit.skeleton.name(j));
    parents.push_back(sit.skeleton.parent(j));
    offsets.push_back(sit.skeleton.offset(j));
  }
  for (int k = 0; k < extra; ++k) {
    const bool left = k % 2 == 0;
    const int wrist = static_cast<int>(left ? body::Smpl::kLeftWrist : body::Smpl::kRightWrist);
    const int in_chain = (k / 2) % 4;
    names.push_back("extra" + std::to_string(k));
    parents.push_back(in_chain == 0 ? wrist : static_cast<int>(names.size()) - 3);
    const int finger = k / 8;  // which finger-like chain, for its spread
    offsets.push_back(Vec3(left ? 0.02 : -0.02, 0.0, 0.004 * finger));
  }
  body::Motion m;
  m.skeleton = body::Skeleton::create(names, parents, offsets).value();
  m.frame_time_s = sit.frame_time_s;
  m.channels = sit.channels;
  m.channels.resize(names.size(), sit.channels.back());
  for (const body::Pose& p : sit.frames) {
    body::Pose q = p;
    for (int k = 0; k < extra; ++k) {
      q.local_rotations.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Vec3::UnitX())));
    }
    m.frames.push_back(q);
  }
  std::string path = dir + "/rig" + std::to_string(names.size()) + ".bvh";
  EXPECT_TRUE(body::write_bvh(path, m, 0.01).ok());
  return path;
}

// 150 joints over UDP: hoi-rig packs the rotations so every frame fits a datagram, and the
// daemon solves every one; a skeleton too big even packed is refused by hoi-rig, not sent.
TEST(Daemon, BigRigsOverUdpArePackedOrRefused) {
  auto d = Daemon::start("bigudp", pair_yaml(/*latest_frame_wins=*/false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string dir = (*d)->dir();
  const std::size_t n = sit_motion().frames.size();
  const std::string bvh150 = big_rig_bvh(dir, 128);
  EXPECT_EQ(run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion", bvh150,
                         "--performer", "big", "--udp", "--rate", "120"},
                        120, dir + "/rig150.log"),
            0);
  std::ifstream log(dir + "/rig150.log");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("with packed rotations"), std::string::npos) << text.str();
  EXPECT_TRUE((*d)->wait_metric("hoi_frames_solved_total", static_cast<double>(n))) << (*d)->log();
  EXPECT_EQ((*d)->metric("hoi_frames_solved_total"), static_cast<double>(n));
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"bad_datagram\"}"), 0.0);
  // 250 joints do not fit even packed: hoi-rig says so and fails, sending nothing.
  const std::string bvh250 = big_rig_bvh(dir, 228);
  EXPECT_EQ(run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion", bvh250,
                         "--performer", "huge", "--udp"},
                        120, dir + "/rig250.log"),
            1);
  std::ifstream log2(dir + "/rig250.log");
  std::stringstream text2;
  text2 << log2.rdbuf();
  EXPECT_NE(text2.str().find("above the 1200-byte datagram limit"), std::string::npos)
      << text2.str();
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"bad_datagram\"}"), 0.0);
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// A frame that poses the source object (a lifted, tilted glass): the person is read in the
// object's frame as posed, and the target object moves the same way in the room. Known answer:
// the person and the object moved together by M give the avatar of the unmoved frame moved by
// M, and AvatarPose.target_object_pose is M (the test room places both objects at the origin).
TEST(Daemon, FramesThatPoseTheSourceObjectMoveTheTarget) {
  auto d = Daemon::start("objpose", pair_yaml(/*latest_frame_wins=*/false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"), {"holder"});
  ASSERT_TRUE(sub);
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 1));
  auto r = rig(**d, "holder");
  ASSERT_TRUE(r);
  const Eigen::Quaterniond m_rot(Eigen::AngleAxisd(0.5, Vec3(1, 2, 0.5).normalized()));
  const Vec3 m_t(0.3, 0.25, -0.4);
  const hoi::v1::SkeletonFrame& still = sit_motion().frames[100];  // seated
  hoi::v1::SkeletonFrame moved = still;
  {
    const Vec3 root(still.root_position_m(0), still.root_position_m(1), still.root_position_m(2));
    const Vec3 p = m_rot * root + m_t;
    for (int k = 0; k < 3; ++k) moved.set_root_position_m(k, static_cast<float>(p[k]));
    const Eigen::Quaterniond q0(still.local_rotations(3), still.local_rotations(0),
                                still.local_rotations(1), still.local_rotations(2));
    const Eigen::Quaterniond q = m_rot * q0;
    moved.set_local_rotations(0, static_cast<float>(q.x()));
    moved.set_local_rotations(1, static_cast<float>(q.y()));
    moved.set_local_rotations(2, static_cast<float>(q.z()));
    moved.set_local_rotations(3, static_cast<float>(q.w()));
    wire::encode_object_pose(m_t, m_rot, moved.mutable_source_object_pose());
  }
  std::uint64_t seq = 0;
  // The last pose of `n` copies of `frame` (the solver settles on a repeated frame).
  auto settle = [&](const hoi::v1::SkeletonFrame& frame, int n, hoi::v1::AvatarPose* out) {
    for (int i = 0; i < n; ++i) {
      Envelope e;
      *e.mutable_frame() = frame;
      e.mutable_frame()->set_sequence(++seq);
      ASSERT_TRUE(r->send(e).ok());
    }
    Envelope e;
    const std::uint64_t last = seq;
    ASSERT_TRUE(receive_until(sub.get(), &e, [&](const Envelope& x) {
      return x.has_pose() && x.pose().source_sequence() == last;
    }));
    *out = e.pose();
  };
  hoi::v1::AvatarPose a, b, c;
  settle(still, 30, &a);
  EXPECT_FALSE(a.has_target_object_pose());
  settle(moved, 30, &b);
  ASSERT_TRUE(b.has_target_object_pose());
  Vec3 t;
  Eigen::Quaterniond q;
  ASSERT_TRUE(wire::decode_object_pose(b.target_object_pose(), &t, &q).ok());
  EXPECT_LT((t - m_t).norm(), 1e-5);
  EXPECT_LT(q.angularDistance(m_rot), 1e-5);
  ASSERT_EQ(a.joint_positions_m_size(), b.joint_positions_m_size());
  double worst = 0;
  for (int j = 0; j < a.joint_positions_m_size() / 3; ++j) {
    const Vec3 pa(a.joint_positions_m(3 * j), a.joint_positions_m(3 * j + 1),
                  a.joint_positions_m(3 * j + 2));
    const Vec3 pb(b.joint_positions_m(3 * j), b.joint_positions_m(3 * j + 1),
                  b.joint_positions_m(3 * j + 2));
    worst = std::max(worst, (m_rot * pa + m_t - pb).norm());
  }
  EXPECT_LT(worst, 2e-3) << "the avatar did not move with the object";
  settle(still, 30, &c);  // without the pose: the configured placement again
  EXPECT_FALSE(c.has_target_object_pose());
  // A malformed object pose refuses the frame with the field named; the rig stays connected.
  hoi::v1::SkeletonFrame bad = moved;
  bad.mutable_source_object_pose()->mutable_position_m()->RemoveLast();
  Envelope e;
  *e.mutable_frame() = bad;
  e.mutable_frame()->set_sequence(++seq);
  const double bad_before = (*d)->metric("hoi_drops_total{reason=\"bad_frame\"}");
  ASSERT_TRUE(r->send(e).ok());
  auto err = expect_error(r.get());
  ASSERT_TRUE(err.ok()) << err.status().to_string();
  EXPECT_EQ(err->code(), Error::INVALID_ARGUMENT);
  EXPECT_NE(err->message().find("source_object_pose"), std::string::npos) << err->message();
  EXPECT_FALSE(err->fatal());
  EXPECT_TRUE((*d)->wait_metric("hoi_drops_total{reason=\"bad_frame\"}", bad_before + 1));
  settle(moved, 2, &b);
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// Recordings chain the tools: hoi-rig records what it sends, hoi-sub what it receives;
// hoi-rig replays a subscriber's recording, and hoi-retarget reads a rig's.
TEST(Daemon, RecordingsReplayAndRetarget) {
  auto d = Daemon::start("rec", pair_yaml(false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string dir = (*d)->dir();
  const std::size_t n = sit_motion().frames.size();
  srv::ChildProcess sub =
      spawn_process({HOI_SUB_BIN, "--server", (*d)->endpoint("subscribe_tcp"), "--count",
                     std::to_string(2 * n), "--record", dir + "/sub.hoirec", "--duration", "60",
                     "--performer", "gina", "--performer", "gina2", "--bvh", dir + "/sub.bvh"},
                    dir + "/sub.log");
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 1));
  ASSERT_EQ(run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion",
                         test_assets().sit_bvh, "--performer", "gina", "--rate", "240", "--record",
                         dir + "/rig.hoirec"},
                        120, dir + "/rig.log"),
            0);
  // The subscriber's recording of gina, replayed as gina2.
  srv::ChildProcess replay =
      spawn_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion",
                     dir + "/rig.hoirec", "--performer", "gina2", "--rate", "240"},
                    dir + "/replay.log");
  EXPECT_EQ(wait_process(replay, 120), 0);
  EXPECT_EQ(wait_process(sub, 90), 0);
  auto rig_rec = wire::read_recording(dir + "/rig.hoirec");
  ASSERT_TRUE(rig_rec.ok()) << rig_rec.status().to_string();
  ASSERT_EQ(rig_rec->size(), n + 1);  // Hello + frames
  EXPECT_TRUE((*rig_rec)[0].has_hello());
  EXPECT_EQ(poses_of(dir + "/sub.hoirec", "gina").size(), n);
  EXPECT_EQ(poses_of(dir + "/sub.hoirec", "gina2").size(), n);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sub.bvh"));
  // A subscriber recording replays too (its poses become frames).
  auto sub_motion = wire::recorded_motion(*wire::read_recording(dir + "/sub.hoirec"), "gina");
  ASSERT_TRUE(sub_motion.ok()) << sub_motion.status().to_string();
  EXPECT_EQ(sub_motion->frames.size(), n);
  EXPECT_FALSE(wire::recorded_motion(*wire::read_recording(dir + "/sub.hoirec"), "")
                   .ok());  // two performers
  EXPECT_EQ(run_process({HOI_RETARGET_BIN, "--motion", dir + "/sub.hoirec", "--performer", "gina",
                         "--map", test_assets().map, "--out", dir + "/retargeted.bvh"},
                        120, dir + "/retarget.log"),
            0);
  EXPECT_EQ(run_process({HOI_RETARGET_BIN, "--motion", dir + "/rig.hoirec", "--map",
                         test_assets().map, "--out", dir + "/retargeted_rig.bvh"},
                        120, dir + "/retarget.log"),
            0);
  auto bvh = body::read_bvh(dir + "/retargeted_rig.bvh", 1.0);
  ASSERT_TRUE(bvh.ok()) << bvh.status().to_string();
  EXPECT_EQ(bvh->frames.size(), n);
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, LateJoinerGetsInfoAndLatestPoseAtOnce) {
  auto d = Daemon::start("late", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto r = rig(**d, "carol");
  ASSERT_TRUE(r);
  for (std::uint64_t s = 1; s <= 10; ++s) ASSERT_TRUE(send_frame(r.get(), s, s).ok());
  // Latest frame wins: every accepted frame is solved or skipped as stale.
  ASSERT_TRUE((*d)->wait_metric("hoi_frames_in_total", 10));
  wait_until(
      [&] {
        return (*d)->metric("hoi_frames_solved_total") +
                   (*d)->metric("hoi_drops_total{reason=\"stale\"}") >=
               10;
      },
      20);
  EXPECT_EQ(
      (*d)->metric("hoi_frames_solved_total") + (*d)->metric("hoi_drops_total{reason=\"stale\"}"),
      10);
  auto s = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(s);
  Envelope e;
  ASSERT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) { return x.has_performer_info(); }));
  EXPECT_EQ(e.performer_info().performer(), "carol");
  EXPECT_TRUE(e.performer_info().active());
  EXPECT_EQ(e.performer_info().skeleton().names_size(), sit_motion().skeleton.names_size());
  // Every SMPL-22 role is played by a joint of the sit-down's skeleton, pelvis by the root.
  ASSERT_EQ(e.performer_info().role_joints_size(), 22);
  EXPECT_EQ(e.performer_info().role_joints(0), 0);
  for (const int j : e.performer_info().role_joints()) {
    EXPECT_GE(j, 0);
    EXPECT_LT(j, sit_motion().skeleton.names_size());
  }
  ASSERT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) { return x.has_pose(); }));
  EXPECT_EQ(e.pose().source_sequence(), 10u);  // the latest, without waiting for a new frame
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, MalformedInputIsAnsweredCountedAndHarmless) {
  // Two I/O threads: sessions, listeners and shutdown must hold up under real concurrency
  // (this test also runs under the tsan preset).
  auto d = Daemon::start("bad", pair_yaml(false) + "threads: {io: 2, workers: 2}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  Daemon& daemon = **d;
  auto good_sub = subscriber(daemon.endpoint("subscribe_tcp"), {"good"});
  ASSERT_TRUE(good_sub);
  ASSERT_TRUE(daemon.wait_metric("hoi_subscribers", 1));

  auto fatal = [&](const std::string& endpoint, const std::string& bytes, Error::Code code,
                   const char* what) {
    auto c = connect_or_die(endpoint);
    ASSERT_TRUE(c) << what;
    ASSERT_TRUE(c->send_raw(bytes).ok()) << what;
    auto err = expect_error(c.get());
    ASSERT_TRUE(err.ok()) << what << ": " << err.status().to_string();
    EXPECT_EQ(err->code(), code) << what << ": " << err->message();
    EXPECT_TRUE(err->fatal()) << what;
    // ... and the daemon closes the connection.
    Envelope e;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bool closed = false;
    while (!closed && std::chrono::steady_clock::now() < deadline) {
      auto got = c->receive(&e, 0.1);
      closed = !got.ok();
    }
    EXPECT_TRUE(closed) << what;
  };
  auto framed = [](const Envelope& e) {
    std::string out;
    wire::append_delimited(e, &out);
    return out;
  };
  const std::string ingest = daemon.endpoint("ingest_tcp");
  fatal(ingest, std::string("\x05garbage-bytes-here", 19), Error::BAD_MESSAGE, "garbage");
  {
    std::string huge;
    wire::append_varint(2'000'000'000ull, &huge);
    fatal(ingest, huge, Error::RESOURCE_EXHAUSTED, "2 GB prefix");
  }
  {
    Envelope e;
    e.mutable_hello()->mutable_version()->set_major(2);
    e.mutable_hello()->set_role(hoi::v1::ROLE_RIG);
    fatal(ingest, framed(e), Error::UNSUPPORTED_VERSION, "version 2");
  }
  {
    Envelope e;
    e.mutable_frame()->set_sequence(1);
    fatal(ingest, framed(e), Error::BAD_MESSAGE, "frame before Hello");
  }
  {
    Envelope e;
    e.mutable_hello()->mutable_version()->set_major(1);
    e.mutable_hello()->set_role(hoi::v1::ROLE_RIG);
    e.mutable_hello()->set_performer("x");
    *e.mutable_hello()->mutable_skeleton() = sit_motion().skeleton;
    fatal(daemon.endpoint("subscribe_tcp"), framed(e), Error::BAD_MESSAGE,
          "rig on the subscriber port");
    e.mutable_hello()->mutable_skeleton()->set_parents(2, 5);
    fatal(ingest, framed(e), Error::INVALID_ARGUMENT, "bad skeleton");
    e.mutable_hello()->set_performer("no spaces allowed");
    fatal(ingest, framed(e), Error::INVALID_ARGUMENT, "bad performer name");
  }
  {
    // Truncated: a prefix promising more than is sent, then a close. Nothing to answer.
    auto c = connect_or_die(ingest);
    ASSERT_TRUE(c->send_raw(std::string("\x40\x0a\x02", 3)).ok());
    c->close();
  }
  // A rig whose bad frames are refused one by one while its connection stays up.
  hoi::v1::Welcome welcome;
  auto r = rig(daemon, "good", &welcome);
  ASSERT_TRUE(r);
  {
    Envelope e;
    *e.mutable_frame() = sit_motion().frames[0];
    e.mutable_frame()->set_sequence(1);
    e.mutable_frame()->mutable_local_rotations()->RemoveLast();
    ASSERT_TRUE(r->send(e).ok());
    auto err = expect_error(r.get());
    ASSERT_TRUE(err.ok());
    EXPECT_EQ(err->code(), Error::INVALID_ARGUMENT);
    EXPECT_FALSE(err->fatal());
    *e.mutable_frame() = sit_motion().frames[0];
    e.mutable_frame()->set_sequence(2);
    e.mutable_frame()->set_local_rotations(9, std::numeric_limits<float>::quiet_NaN());
    ASSERT_TRUE(r->send(e).ok());
    err = expect_error(r.get());
    ASSERT_TRUE(err.ok());
    EXPECT_EQ(err->code(), Error::INVALID_ARGUMENT);
  }
  // UDP: forged token, garbage, a datagram over 1200 bytes, a non-frame.
  {
    boost::asio::io_context io;
    boost::asio::ip::udp::socket u(io, boost::asio::ip::udp::v4());
    const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"),
                                            daemon.port("ingest_udp"));
    Envelope e;
    *e.mutable_frame() = sit_motion().frames[0];
    e.mutable_frame()->set_sequence(100);
    e.set_session_token(std::string(16, 'x'));
    u.send_to(boost::asio::buffer(e.SerializeAsString()), to);
    u.send_to(boost::asio::buffer(std::string("\xff\xff\xff\xff", 4)), to);
    u.send_to(boost::asio::buffer(std::string(1300, 'a')), to);
    Envelope hb;
    hb.mutable_heartbeat();
    hb.set_session_token(welcome.session_token());
    u.send_to(boost::asio::buffer(hb.SerializeAsString()), to);
    EXPECT_TRUE(daemon.wait_metric("hoi_drops_total{reason=\"unknown_token\"}", 1));
    EXPECT_TRUE(daemon.wait_metric("hoi_drops_total{reason=\"bad_datagram\"}", 3));
    // A frame with the real token is accepted.
    e.set_session_token(welcome.session_token());
    u.send_to(boost::asio::buffer(e.SerializeAsString()), to);
    EXPECT_TRUE(daemon.wait_metric("hoi_frames_in_udp_total", 1));
  }
  // WebSocket: a garbage message.
  {
    auto ws = connect_or_die("ws://" + daemon.endpoint("http") + "/v1/stream");
    ASSERT_TRUE(ws);
    ASSERT_TRUE(ws->send_raw("\x07nonsense").ok());
    auto err = expect_error(ws.get());
    ASSERT_TRUE(err.ok()) << err.status().to_string();
    EXPECT_EQ(err->code(), Error::BAD_MESSAGE);
    // After the fatal error the daemon ends the WebSocket with a close frame (1000), not a
    // bare TCP close (which browsers report as 1006).
    Envelope after;
    auto next = ws->receive(&after, 10.0);
    ASSERT_FALSE(next.ok());
    EXPECT_NE(next.status().message().find("WebSocket close 1000"), std::string::npos)
        << next.status().to_string();
  }
  EXPECT_NE(http_get(daemon.endpoint("http"), "/nothing-here").find("404"), std::string::npos);
  // Through all of it, the well-behaved clients are served: the rig's good frames arrive.
  for (std::uint64_t s = 200; s < 230; ++s) ASSERT_TRUE(send_frame(r.get(), s, s).ok());
  Envelope e;
  std::uint64_t last = 0;
  int poses = 0;
  while (last < 229 &&
         receive_until(good_sub.get(), &e, [](const Envelope& x) { return x.has_pose(); })) {
    last = e.pose().source_sequence();
    ++poses;
  }
  EXPECT_EQ(last, 229u);
  EXPECT_GE(poses, 30);  // 30 TCP frames and the UDP one
  EXPECT_GE(daemon.metric("hoi_bad_messages_total"), 4);
  EXPECT_GE(daemon.metric("hoi_drops_total{reason=\"bad_frame\"}"), 2);
  EXPECT_GE(daemon.metric("hoi_version_mismatches_total"), 1);
  EXPECT_GE(daemon.metric("hoi_oversized_messages_total"), 1);
  EXPECT_TRUE(daemon.alive());
  EXPECT_EQ(daemon.stop(), 0) << daemon.log();
}

// Seeded random bytes, and mutations of valid conversations, thrown at every listener of a
// live daemon: it must keep serving.
TEST(Daemon, SurvivesAStormOfMutatedInput) {
  auto d = Daemon::start("storm", pair_yaml(true) + "threads: {io: 2, workers: 2}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  Daemon& daemon = **d;
  std::mt19937 rng(2026);
  // A valid rig conversation to mutate.
  std::string valid;
  {
    Envelope h;
    h.mutable_hello()->mutable_version()->set_major(1);
    h.mutable_hello()->set_role(hoi::v1::ROLE_RIG);
    h.mutable_hello()->set_performer("storm");
    *h.mutable_hello()->mutable_skeleton() = sit_motion().skeleton;
    wire::append_delimited(h, &valid);
    for (std::uint64_t i = 1; i <= 5; ++i) {
      Envelope f;
      *f.mutable_frame() = sit_motion().frames[i];
      f.mutable_frame()->set_sequence(i);
      wire::append_delimited(f, &valid);
    }
  }
  auto mutate = [&](std::string bytes) {
    const int ops = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < ops && !bytes.empty(); ++k) {
      const std::size_t at = rng() % bytes.size();
      switch (rng() % 4) {
        case 0:
          bytes[at] = static_cast<char>(rng());
          break;
        case 1:
          bytes.erase(at, 1 + rng() % 16);
          break;
        case 2:
          bytes.insert(at, std::string(1 + rng() % 16, static_cast<char>(rng())));
          break;
        default:
          bytes.resize(at);
          break;
      }
    }
    return bytes;
  };
  const std::vector<std::string> tcp = {daemon.endpoint("ingest_tcp"),
                                        daemon.endpoint("subscribe_tcp"),
                                        "ws://" + daemon.endpoint("http") + "/v1/stream"};
  for (int i = 0; i < 120; ++i) {
    auto c = StreamClient::connect(tcp[static_cast<std::size_t>(i) % tcp.size()]);
    ASSERT_TRUE(c.ok()) << "connection " << i << ": " << c.status().to_string();
    std::string bytes = i % 3 == 0 ? std::string(rng() % 300, '\0') : mutate(valid);
    for (char& b : bytes) {
      if (i % 3 == 0) b = static_cast<char>(rng());
    }
    (void)(*c)->send_raw(bytes);
    Envelope e;
    (void)(*c)->receive(&e, 0.01);
  }
  {
    boost::asio::io_context io;
    boost::asio::ip::udp::socket u(io, boost::asio::ip::udp::v4());
    const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"),
                                            daemon.port("ingest_udp"));
    for (int i = 0; i < 500; ++i) {
      const std::string dgram =
          mutate(valid.substr(0, std::min<std::size_t>(valid.size(), 1 + rng() % 1400)));
      boost::system::error_code ec;
      u.send_to(boost::asio::buffer(dgram), to, 0, ec);
    }
  }
  // Still serving: a fresh rig and subscriber work.
  auto s = subscriber(daemon.endpoint("subscribe_tcp"), {"after"});
  ASSERT_TRUE(s);
  ASSERT_TRUE(daemon.wait_metric("hoi_subscribers", 1));
  auto r = rig(daemon, "after");
  ASSERT_TRUE(r);
  ASSERT_TRUE(send_frame(r.get(), 1, 1).ok());
  Envelope e;
  EXPECT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) { return x.has_pose(); }));
  EXPECT_TRUE(daemon.alive());
  EXPECT_EQ(daemon.stop(), 0) << daemon.log();
}

// A subscriber that floods Subscribes and never reads piles up PerformerInfos (never
// dropped): past 8 MiB unread it is disconnected, and the daemon goes on serving.
TEST(Daemon, UnreadNeverDroppedMessagesCloseTheConnection) {
  auto d = Daemon::start("flood", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto r = rig(**d, "jade");
  ASSERT_TRUE(r);
  auto flood = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(flood);
  Envelope sub;
  sub.mutable_subscribe();
  std::string one;
  wire::append_delimited(sub, &one);
  std::string many;
  for (int i = 0; i < 30000; ++i) many += one;
  (void)flood->send_raw(many);
  EXPECT_TRUE((*d)->wait_metric("hoi_queue_overflows_total", 1)) << (*d)->log();
  auto s = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(s);
  Envelope e;
  EXPECT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) { return x.has_performer_info(); }));
  EXPECT_TRUE((*d)->alive());
  EXPECT_EQ((*d)->stop(), 0);
}

// /metrics parses with Prometheus' own checker (Debian's prometheus package).
TEST(Daemon, MetricsPassPromtool) {
  if (!std::filesystem::exists("/usr/bin/promtool"))
    GTEST_SKIP() << "promtool not installed (Debian: prometheus)";
  auto d = Daemon::start("promtool", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto r = rig(**d, "ivy");
  ASSERT_TRUE(r);
  for (std::uint64_t s = 1; s <= 20; ++s) ASSERT_TRUE(send_frame(r.get(), s, s).ok());
  ASSERT_TRUE((*d)->wait_metric("hoi_frames_in_total", 20));
  const std::string response = http_get((*d)->endpoint("http"), "/metrics");
  ASSERT_NE(response.find("200 OK"), std::string::npos);
  ASSERT_NE(response.find("text/plain; version=0.0.4"), std::string::npos);
  const std::string body = response.substr(response.find("\r\n\r\n") + 4);
  const std::string file = (*d)->dir() + "/metrics.txt";
  std::ofstream(file) << body;
  const std::string log = (*d)->dir() + "/promtool.log";
  EXPECT_EQ(run_process({"/bin/sh", "-c", "/usr/bin/promtool check metrics < " + file}, 60, log),
            0);
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "") << "promtool: " << ss.str();  // no lint findings either
  EXPECT_NE(body.find("hoi_solve_seconds_bucket{le=\"+Inf\"} "), std::string::npos);
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, StuckSubscriberDoesNotDelayOthers) {
  // frame_queue holds the whole run: under ThreadSanitizer, with another test's daemon on the
  // other core, the solver may fall behind for a while; no frame may be lost for that.
  auto d = Daemon::start("slow", pair_yaml(false,
                                           "  send_buffer_bytes: 4096\n  subscriber_queue: 256\n"
                                           "  frame_queue: 2000\n"));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto stuck = subscriber((*d)->endpoint("subscribe_tcp"));  // never reads again
  auto good = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(stuck && good);
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 2));
  auto r = rig(**d, "dave");
  ASSERT_TRUE(r);
  constexpr std::uint64_t kFrames = 1500;
  std::uint64_t received = 0, last = 0;
  bool in_order = true;
  // The good subscriber reads as a live client does, on its own thread.
  std::thread reader([&] {
    Envelope e;
    while (last < kFrames &&
           receive_until(good.get(), &e, [](const Envelope& x) { return x.has_pose(); })) {
      in_order = in_order && e.pose().source_sequence() == last + 1;
      last = e.pose().source_sequence();
      ++received;
    }
  });
  // 200 Hz: above capture rates, and within what the solver keeps up with even under
  // ThreadSanitizer (a faster rig would overflow the pair's frame queue instead).
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t s = 1; s <= kFrames; ++s) {
    std::this_thread::sleep_until(next += std::chrono::milliseconds(5));
    ASSERT_TRUE(send_frame(r.get(), s, s).ok());
  }
  reader.join();
  EXPECT_EQ(received, kFrames);
  EXPECT_TRUE(in_order);
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"frame_queue\"}"), 0);
  // The stuck one lost its oldest poses instead of holding anyone up.
  EXPECT_GT((*d)->metric("hoi_drops_total{reason=\"subscriber_queue\"}"), 0);
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, ReconnectingRigResumesItsPerformer) {
  auto d = Daemon::start("resume", pair_yaml(false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  hoi::v1::Welcome w;
  auto r1 = rig(**d, "erin", &w);
  ASSERT_TRUE(r1);
  EXPECT_FALSE(w.resumed());
  EXPECT_EQ(w.session_token().size(), 16u);
  EXPECT_EQ(w.pair_id(), "chairs");
  for (std::uint64_t s = 1; s <= 5; ++s) ASSERT_TRUE(send_frame(r1.get(), s, s).ok());
  ASSERT_TRUE((*d)->wait_metric("hoi_frames_solved_total", 5));
  // A second live rig for the same performer is refused.
  {
    auto c = connect_or_die((*d)->endpoint("ingest_tcp"));
    hoi::v1::Hello h;
    h.set_role(hoi::v1::ROLE_RIG);
    h.set_performer("erin");
    *h.mutable_skeleton() = sit_motion().skeleton;
    auto again = c->hello(h);
    ASSERT_FALSE(again.ok());
    EXPECT_NE(again.status().message().find("ALREADY_EXISTS"), std::string::npos)
        << again.status().message();
  }
  // The rig comes back (its frame numbers start again at 1) and resumes, once the daemon has
  // closed its old session (which detaches the performer before it counts the close).
  const double closed = (*d)->metric("hoi_connections_closed_total");
  r1->close_gracefully();
  ASSERT_TRUE((*d)->wait_metric("hoi_connections_closed_total", closed + 1, 10));
  std::unique_ptr<StreamClient> r2 = connect_or_die((*d)->endpoint("ingest_tcp"));
  ASSERT_TRUE(r2);
  {
    hoi::v1::Hello h;
    h.set_role(hoi::v1::ROLE_RIG);
    h.set_performer("erin");
    *h.mutable_skeleton() = sit_motion().skeleton;
    auto again = r2->hello(h);
    ASSERT_TRUE(again.ok()) << again.status().to_string();
    EXPECT_TRUE(again->resumed());
  }
  for (std::uint64_t s = 1; s <= 5; ++s) ASSERT_TRUE(send_frame(r2.get(), 5 + s, s).ok());
  EXPECT_TRUE((*d)->wait_metric("hoi_frames_solved_total", 10));
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"out_of_order\"}"), 0);
  EXPECT_EQ((*d)->metric("hoi_performers"), 1);
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, PerformerLeavesWhenItsRigDoesNotComeBack) {
  auto d = Daemon::start("linger", pair_yaml(true, "  performer_linger_s: 0.2\n"));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto s = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 1));
  auto r = rig(**d, "hana");
  ASSERT_TRUE(r);
  Envelope e;
  ASSERT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) { return x.has_performer_info(); }));
  EXPECT_TRUE(e.performer_info().active());
  r->close_gracefully();
  ASSERT_TRUE(receive_until(s.get(), &e, [](const Envelope& x) {
    return x.has_performer_info() && !x.performer_info().active();
  }));
  EXPECT_EQ(e.performer_info().performer(), "hana");
  EXPECT_EQ((*d)->metric("hoi_performers"), 0);
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, KernelDropsOfUdpDatagramsAreCounted) {
  // The daemon is stopped (SIGSTOP) while datagrams pour in: its receive buffer fills and the
  // kernel drops the rest. After SIGCONT the count arrives with the next datagram read
  // (SO_RXQ_OVFL) and shows as hoi_drops_total{reason="udp_kernel"}.
  auto d = Daemon::start("udp_kernel_drops", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  Daemon& daemon = **d;
  EXPECT_EQ(daemon.metric("hoi_drops_total{reason=\"udp_kernel\"}"), 0.0);
  boost::asio::io_context io;
  boost::asio::ip::udp::socket u(io, boost::asio::ip::udp::v4());
  const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"),
                                          daemon.port("ingest_udp"));
  daemon.signal(SIGSTOP);
  // 4 MiB of buffer holds a few thousand small datagrams (each costs its kernel buffer, ~1 KiB).
  const std::string junk(64, 'x');
  boost::system::error_code ec;
  int sent = 0;
  for (int i = 0; i < 30000; ++i) {
    u.send_to(boost::asio::buffer(junk), to, 0, ec);
    sent += ec ? 0 : 1;
  }
  daemon.signal(SIGCONT);
  // The kernel's drop count arrives with the next datagram the daemon reads: after each look
  // at the counters one more datagram goes out, until the daemon has accounted for all sent.
  const std::string kernel_name = "hoi_drops_total{reason=\"udp_kernel\"}",
                    bad_name = "hoi_drops_total{reason=\"bad_datagram\"}";
  double kernel = 0, read = 0;
  wait_until(
      [&] {
        kernel = daemon.metric(kernel_name);
        read = daemon.metric(bad_name);
        if (kernel + read >= sent) return true;
        u.send_to(boost::asio::buffer(junk), to, 0, ec);
        sent += ec ? 0 : 1;
        return false;
      },
      20);
  std::printf("sent %d datagrams: the kernel dropped %.0f, the daemon read %.0f\n", sent, kernel,
              read);
  EXPECT_GE(kernel, 1.0) << daemon.log();
  EXPECT_EQ(kernel + read, static_cast<double>(sent));
  EXPECT_TRUE(daemon.alive());
}

TEST(Daemon, SighupReopensTheLogFile) {
  const std::string log_dir = test_assets().dir + "/sighup";
  std::filesystem::create_directories(log_dir);
  const std::string log = log_dir + "/hoi.log";
  auto d = Daemon::start("sighup", pair_yaml(true) + "log: {file: " + log + "}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  ASSERT_TRUE(std::filesystem::exists(log));
  std::filesystem::rename(log, log + ".1");  // as logrotate does
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  // One SIGHUP must do; it is sent again every 5 s only so that a signal lost under a loaded
  // ThreadSanitizer run (seen once in CI: no "reopening" line in either file after 10 s) does
  // not fail the test — how many it took is printed, and the old file must show the first.
  int sent = 0;
  auto next_send = std::chrono::steady_clock::now();
  std::string text;
  wait_until(
      [&] {
        if (std::chrono::steady_clock::now() >= next_send) {
          (*d)->signal(SIGHUP);
          ++sent;
          next_send += std::chrono::seconds(5);
        }
        text = read(log);
        return text.find("logs reopened") != std::string::npos;
      },
      20);
  EXPECT_NE(text.find("logs reopened"), std::string::npos)
      << "after " << sent << " SIGHUP(s); new file:\n"
      << text << "\nold file:\n"
      << read(log + ".1");
  EXPECT_NE(read(log + ".1").find("SIGHUP: reopening logs"), std::string::npos);
  if (sent > 1) std::printf("SIGHUP had to be sent %d times\n", sent);
  EXPECT_TRUE((*d)->alive());
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Daemon, ShutdownNotifiesConnectedClientsAndExitsZero) {
  auto d = Daemon::start("shutdown", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto r = rig(**d, "frank");
  auto s = subscriber((*d)->endpoint("subscribe_tcp"));
  auto ws = subscriber("ws://" + (*d)->endpoint("http") + "/v1/stream");
  ASSERT_TRUE(r && s && ws);
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 2));
  std::thread stopper([&] { EXPECT_EQ((*d)->stop(), 0); });
  for (StreamClient* c : {r.get(), s.get(), ws.get()}) {
    auto err = expect_error(c);
    ASSERT_TRUE(err.ok()) << err.status().to_string();
    EXPECT_EQ(err->code(), Error::UNAVAILABLE);
    EXPECT_TRUE(err->fatal());
  }
  stopper.join();
}

TEST(Daemon, IdleClientsAreClosedAndConnectionLimitsHold) {
  auto d = Daemon::start("limits", pair_yaml(true, "  max_connections: 2\n") + "");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto a = subscriber((*d)->endpoint("subscribe_tcp"));
  auto b = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 2));
  auto c = connect_or_die((*d)->endpoint("subscribe_tcp"));
  auto err = expect_error(c.get());
  ASSERT_TRUE(err.ok()) << err.status().to_string();
  EXPECT_EQ(err->code(), Error::RESOURCE_EXHAUSTED);
  EXPECT_GE((*d)->metric("hoi_refused_connections_total"), 1);
  EXPECT_EQ((*d)->stop(), 0);

  auto d2 =
      Daemon::start("idle", pair_yaml(true).replace(pair_yaml(true).find("idle_timeout_s: 30"), 18,
                                                    "idle_timeout_s: 0.3"));
  ASSERT_TRUE(d2.ok()) << d2.status().to_string();
  auto quiet = subscriber((*d2)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(quiet);
  err = expect_error(quiet.get(), 10);
  ASSERT_TRUE(err.ok()) << err.status().to_string();
  EXPECT_EQ(err->code(), Error::UNAVAILABLE);
  EXPECT_NE(err->message().find("idle"), std::string::npos);
  EXPECT_GE((*d2)->metric("hoi_idle_timeouts_total"), 1);
  EXPECT_EQ((*d2)->stop(), 0);
}

TEST(Daemon, BadConfigFailsBeforeBindingAndCheckValidates) {
  const std::string dir = test_assets().dir;
  {
    std::ofstream(dir + "/bad.yaml")
        << "room: x\npairs:\n  - id: p\n    map: " << test_assets().map << "\n    presett: chair\n";
  }
  const std::string log = dir + "/bad.log";
  EXPECT_EQ(run_process({HOI_SERVERD_BIN, "--config", dir + "/bad.yaml"}, 30, log), 2);
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("bad.yaml:5:5: pairs[0].presett: unknown key"), std::string::npos)
      << ss.str();
  EXPECT_EQ(ss.str().find("listening"), std::string::npos);
  { std::ofstream(dir + "/good.yaml") << pair_yaml(true); }
  EXPECT_EQ(run_process({HOI_SERVERD_BIN, "--config", dir + "/good.yaml", "--check"}, 30,
                        dir + "/check.log"),
            0);
  EXPECT_EQ(
      run_process({HOI_SERVERD_BIN, "--config", dir + "/missing.yaml"}, 30, dir + "/missing.log"),
      2);
  // A port in use: the second daemon fails to start, naming the endpoint.
  auto d = Daemon::start("port", pair_yaml(true));
  ASSERT_TRUE(d.ok());
  {
    std::ofstream(dir + "/clash.yaml") << "listen:\n  ingest_tcp: " << (*d)->endpoint("ingest_tcp")
                                       << "\n  ingest_udp: ''\n  subscribe_tcp: ''\n  http: ''\n"
                                       << pair_yaml(true);
  }
  EXPECT_EQ(run_process({HOI_SERVERD_BIN, "--config", dir + "/clash.yaml"}, 30, dir + "/clash.log"),
            1);
  EXPECT_EQ((*d)->stop(), 0);
}

}  // namespace
}  // namespace hoi::test
