// VMC without the daemon: the encoder's bundle decodes (with liblo, and with our decoder) to the
// pose it was made from, encoding allocates nothing, and malformed datagrams are refused whole.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <random>
#include <set>
#include <string>

#include "core/assets/sit_motion.h"
#include "core/body/humanoid.h"
#include "core/body/joint_map.h"
#include "server/vmc_decoder.h"
#include "server/vmc_encoder.h"
#include "server/vmc_sender.h"
#include "tests/core/allocation_counter.h"

namespace hoi::srv {
namespace {

using Eigen::Quaterniond;

// The sit-down motion's frame `f` on the SMPL body, with its forward kinematics.
struct Posed {
  body::Skeleton skeleton = body::smpl_skeleton();
  body::Pose pose;
  body::FkState fk;
  explicit Posed(std::size_t f) {
    const body::Motion m = assets::make_sit_down_motion();
    skeleton = m.skeleton;
    pose = m.frames[f % m.frames.size()];
    pose.root_position += Vec3(0.3, 0.0, -0.7);
    fk.resize(skeleton.num_joints());
    body::forward_kinematics(skeleton, pose, &fk);
  }
};

std::unique_ptr<VmcEncoder> encoder_for(const body::Skeleton& s) {
  auto roles = body::make_smpl_joint_map(s, "auto");
  EXPECT_TRUE(roles.ok());
  auto e = VmcEncoder::create(s, *roles);
  EXPECT_TRUE(e.ok()) << e.status().to_string();
  return e.ok() ? std::move(*e) : nullptr;
}

// liblo's own reading of one message of our bundle (path, types, values) at `at`.
struct Seen {
  std::string path, types;
  std::vector<float> floats;
  std::string name;
  int i = 0;
};
std::vector<Seen> read_with_liblo(std::string_view bundle) {
  std::vector<Seen> out;
  EXPECT_EQ(bundle.substr(0, 8), std::string_view("#bundle\0", 8));
  std::size_t at = 16;
  while (at + 4 <= bundle.size()) {
    std::uint32_t size = 0;
    std::memcpy(&size, bundle.data() + at, 4);
    size = lo_otoh32(size);
    at += 4;
    int result = 0;
    std::string copy(bundle.substr(at, size));
    lo_message m = lo_message_deserialise(copy.data(), copy.size(), &result);
    EXPECT_NE(m, nullptr) << "liblo error " << result;
    if (m == nullptr) return out;
    Seen s;
    s.path = copy.c_str();
    s.types = lo_message_get_types(m);
    lo_arg** argv = lo_message_get_argv(m);
    for (std::size_t k = 0; k < s.types.size(); ++k) {
      // Read as bytes: liblo's argument pointers are 4-byte aligned, lo_arg asks for 8.
      const char* at_arg = reinterpret_cast<const char*>(argv[k]);
      if (s.types[k] == 'f') {
        float f = 0;
        std::memcpy(&f, at_arg, sizeof f);
        s.floats.push_back(f);
      }
      if (s.types[k] == 's') s.name = at_arg;
      if (s.types[k] == 'i') std::memcpy(&s.i, at_arg, sizeof s.i);
    }
    lo_message_free(m);
    out.push_back(s);
    at += size;
  }
  EXPECT_EQ(at, bundle.size());
  return out;
}

TEST(VmcEncoder, BundleHoldsRootEveryBoneOkAndTime) {
  const Posed p(40);
  auto enc = encoder_for(p.skeleton);
  ASSERT_NE(enc, nullptr);
  const std::string bundle(enc->encode(p.fk, 12.5));
  const auto msgs = read_with_liblo(bundle);
  ASSERT_EQ(msgs.size(), 1 + enc->bones().size() + 2);
  EXPECT_EQ(msgs[0].path, "/VMC/Ext/Root/Pos");
  EXPECT_EQ(msgs[0].types, "sfffffff");
  EXPECT_EQ(msgs[0].name, "root");
  EXPECT_EQ(msgs[0].floats, (std::vector<float>{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(msgs[1].name, "Hips");
  // The Hips carry the room pose, mirrored into Unity's frame (x negated).
  const Vec3 hips = p.fk.positions[0];
  EXPECT_FLOAT_EQ(msgs[1].floats[0], static_cast<float>(-hips.x()));
  EXPECT_FLOAT_EQ(msgs[1].floats[1], static_cast<float>(hips.y()));
  EXPECT_FLOAT_EQ(msgs[1].floats[2], static_cast<float>(hips.z()));
  std::set<std::string> names;
  for (std::size_t i = 1; i + 2 < msgs.size(); ++i) {
    EXPECT_EQ(msgs[i].path, "/VMC/Ext/Bone/Pos");
    EXPECT_EQ(msgs[i].types, "sfffffff");
    EXPECT_GE(body::find_humanoid_bone(msgs[i].name), 0) << msgs[i].name;
    names.insert(msgs[i].name);
    const Quaterniond q(msgs[i].floats[6], msgs[i].floats[3], msgs[i].floats[4], msgs[i].floats[5]);
    EXPECT_NEAR(q.norm(), 1.0, 1e-6);
  }
  EXPECT_EQ(names.size(), 22u);  // SMPL-22: every role is a bone
  for (const char* b : {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head", "LeftUpperArm",
                        "RightHand", "LeftToes", "RightLowerLeg", "LeftShoulder"}) {
    EXPECT_EQ(names.count(b), 1u) << b;
  }
  EXPECT_EQ(msgs[msgs.size() - 2].path, "/VMC/Ext/OK");
  EXPECT_EQ(msgs[msgs.size() - 2].types, "i");
  EXPECT_EQ(msgs[msgs.size() - 2].i, 1);
  EXPECT_EQ(msgs.back().path, "/VMC/Ext/T");
  EXPECT_EQ(msgs.back().floats, std::vector<float>{12.5f});
}

// Encode (ours → Unity) then decode (Unity → ours) on the sender's own bones: the rig's pose
// reproduces every joint of the original body within float precision.
TEST(VmcEncoder, DecoderReproducesTheEncodedPose) {
  for (const std::size_t f : {0u, 25u, 60u, 99u}) {
    const Posed p(f);
    auto enc = encoder_for(p.skeleton);
    ASSERT_NE(enc, nullptr);
    const std::string bundle(enc->encode(p.fk, 1.0));
    VmcState state;
    auto sum = decode_vmc_datagram(bundle.data(), bundle.size(), &state);
    ASSERT_TRUE(sum.ok()) << sum.status().to_string();
    EXPECT_TRUE(sum->frame_end);
    EXPECT_EQ(sum->bones, 22);
    EXPECT_EQ(sum->messages, 25);
    auto rig = make_vmc_rig(state);
    ASSERT_TRUE(rig.ok()) << rig.status().to_string();
    ASSERT_EQ(rig->skeleton.num_joints(), 22);
    body::Pose got = body::Pose::rest(rig->skeleton);
    vmc_pose(*rig, state, &got);
    body::FkState fk;
    fk.resize(rig->skeleton.num_joints());
    body::forward_kinematics(rig->skeleton, got, &fk);
    auto roles = body::make_smpl_joint_map(rig->skeleton, "unity");
    ASSERT_TRUE(roles.ok());
    EXPECT_EQ(roles->matched(), body::kSmplJoints);
    auto src_roles = body::make_smpl_joint_map(p.skeleton, "auto");
    for (int r = 0; r < body::kSmplJoints; ++r) {
      const auto jr = static_cast<std::size_t>(roles->role_to_joint[static_cast<std::size_t>(r)]);
      const auto js =
          static_cast<std::size_t>(src_roles->role_to_joint[static_cast<std::size_t>(r)]);
      EXPECT_LT((fk.positions[jr] - p.fk.positions[js]).norm(), 1e-5)
          << "frame " << f << " role " << r;
      EXPECT_LT(Quaterniond(fk.rotations[jr]).angularDistance(Quaterniond(p.fk.rotations[js])),
                1e-5);
    }
  }
}

// A sender with every HumanBodyBones bone (fingers, eyes, jaw): its rig has all 55 as joints,
// and the daemon's encoder on that rig sends all 55 back with the values that came in.
TEST(VmcEncoder, EveryHumanoidBoneGoesThroughARig) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  VmcState in;
  for (int b = 0; b < body::kHumanoidBones; ++b) {
    const auto i = static_cast<std::size_t>(b);
    in.bone_positions[i] = b == 0 ? Vec3(0.2, 0.95, -0.4) : Vec3(u(rng), u(rng), u(rng));
    in.bone_rotations[i] = Quaterniond(1.0, u(rng), u(rng), u(rng)).normalized();
    in.has_bone.set(i);
  }
  auto rig = make_vmc_rig(in);
  ASSERT_TRUE(rig.ok()) << rig.status().to_string();
  ASSERT_EQ(rig->skeleton.num_joints(), body::kHumanoidBones);
  body::Pose pose = body::Pose::rest(rig->skeleton);
  vmc_pose(*rig, in, &pose);
  body::FkState fk;
  fk.resize(rig->skeleton.num_joints());
  body::forward_kinematics(rig->skeleton, pose, &fk);
  auto roles = body::make_smpl_joint_map(rig->skeleton, "unity");
  ASSERT_TRUE(roles.ok());
  auto enc = VmcEncoder::create(rig->skeleton, *roles);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ((*enc)->bones().size(), static_cast<std::size_t>(body::kHumanoidBones));
  const std::string bundle((*enc)->encode(fk, 0.0));
  VmcState out;
  auto sum = decode_vmc_datagram(bundle.data(), bundle.size(), &out);
  ASSERT_TRUE(sum.ok()) << sum.status().to_string();
  EXPECT_EQ(sum->bones, body::kHumanoidBones);
  EXPECT_LT(bundle.size(), 5000u);  // docs/serverd.md: a full humanoid's bundle
  for (int b = 0; b < body::kHumanoidBones; ++b) {
    const auto i = static_cast<std::size_t>(b);
    EXPECT_LT((out.bone_positions[i] - in.bone_positions[i]).norm(), 1e-6)
        << body::humanoid_bone_name(b);
    EXPECT_LT(out.bone_rotations[i].angularDistance(in.bone_rotations[i]), 1e-6)
        << body::humanoid_bone_name(b);
  }
}

// STYLE.md rule 10: a pose's bundle is written without touching the heap.
TEST(VmcEncoder, EncodeAllocatesNothing) {
  const Posed p(10);
  auto enc = encoder_for(p.skeleton);
  ASSERT_NE(enc, nullptr);
  (void)enc->encode(p.fk, 0.0);
  long allocations = 0;
  std::size_t bytes = 0;
  {
    test::AllocationCounter count;
    for (int i = 0; i < 100; ++i) bytes += enc->encode(p.fk, 0.01 * i).size();
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(bytes, 100u * 1000u);
}

// The sender follows the live config, sends without allocating once it has resolved a snapshot,
// and counts what the kernel refuses (here: a datagram over UDP's 64 KiB).
TEST(VmcSender, SendsWithoutAllocatingAndCountsRefusals) {
  int rx = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  ASSERT_GE(rx, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(rx, reinterpret_cast<sockaddr*>(&at), sizeof at), 0);
  socklen_t len = sizeof at;
  ASSERT_EQ(::getsockname(rx, reinterpret_cast<sockaddr*>(&at), &len), 0);
  RoomConfig c;
  c.vmc_receivers.push_back({"127.0.0.1", ntohs(at.sin_port), "alice"});
  LiveConfig live(c);
  Counters counters;
  VmcSender sender(&live, &counters);
  EXPECT_TRUE(sender.wants("alice"));
  EXPECT_FALSE(sender.wants("bob"));
  const std::string datagram(2000, 'x');
  char buf[4096];
  int received = 0;
  // Loopback delivers within sendto: each datagram is read at once, so none overflows rx.
  auto read_one = [&] { received += ::recv(rx, buf, sizeof buf, 0) == 2000 ? 1 : 0; };
  sender.send("alice", datagram);
  read_one();
  long allocations = 0;
  {
    test::AllocationCounter count;
    for (int i = 0; i < 50; ++i) {
      if (sender.wants("alice")) sender.send("alice", datagram);
      sender.send("bob", datagram);  // nobody's: nothing sent
      read_one();
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(counters.vmc_bundles_sent.load(), 51u);
  read_one();  // nothing more
  EXPECT_EQ(received, 51);
  sender.send("alice", std::string(70000, 'x'));
  EXPECT_EQ(counters.vmc_send_errors.load(), 1u);
  // A new snapshot without the receiver: no more sends.
  live.publish(RoomConfig{});
  EXPECT_FALSE(sender.wants("alice"));
  sender.send("alice", datagram);
  EXPECT_EQ(counters.vmc_bundles_sent.load(), 51u);
  ::close(rx);
}

// A VMC datagram built with liblo as an app would (a Root, two bones and OK in a bundle nested
// in a bundle), with one value at a time made bad.
std::string sample(float hips_x = 0.1f, float spine_w = 1.0f, const char* ok_types = "i",
                   bool nested = true) {
  lo_bundle outer = lo_bundle_new(LO_TT_IMMEDIATE);
  lo_bundle inner = lo_bundle_new(LO_TT_IMMEDIATE);
  lo_message root = lo_message_new();
  lo_message_add(root, "sfffffff", "root", 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  lo_message hips = lo_message_new();
  lo_message_add(hips, "sfffffff", "Hips", hips_x, 0.9f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  lo_message spine = lo_message_new();
  lo_message_add(spine, "sfffffff", "Spine", 0.0f, 0.1f, 0.0f, 0.0f, 0.0f, 0.0f, spine_w);
  lo_message blend = lo_message_new();
  lo_message_add(blend, "sf", "Joy", 0.5f);
  lo_message ok = lo_message_new();
  if (std::string(ok_types) == "i") {
    lo_message_add_int32(ok, 1);
  } else {
    lo_message_add_float(ok, 1.0f);
  }
  lo_bundle_add_message(inner, "/VMC/Ext/Bone/Pos", hips);
  lo_bundle_add_message(inner, "/VMC/Ext/Bone/Pos", spine);
  lo_bundle_add_message(outer, "/VMC/Ext/Root/Pos", root);
  if (nested) {
    lo_bundle_add_bundle(outer, inner);
  } else {
    lo_bundle_add_message(outer, "/VMC/Ext/Bone/Pos", hips);
  }
  lo_bundle_add_message(outer, "/VMC/Ext/Blend/Val", blend);
  lo_bundle_add_message(outer, "/VMC/Ext/OK", ok);
  std::string out(lo_bundle_length(outer), '\0');
  std::size_t n = 0;
  lo_bundle_serialise(outer, out.data(), &n);
  out.resize(n);
  lo_bundle_free_recursive(outer);
  if (!nested) lo_bundle_free_recursive(inner);
  return out;
}

TEST(VmcDecoder, NestedBundlesAndUnknownMessages) {
  const std::string d = sample();
  VmcState s;
  auto sum = decode_vmc_datagram(d.data(), d.size(), &s);
  ASSERT_TRUE(sum.ok()) << sum.status().to_string();
  EXPECT_EQ(sum->messages, 5);
  EXPECT_EQ(sum->bones, 2);
  EXPECT_EQ(sum->ignored, 1);  // the blend shape
  EXPECT_TRUE(sum->frame_end);
  EXPECT_TRUE(s.has_bone.test(0));
  EXPECT_TRUE(s.has_bone.test(static_cast<std::size_t>(body::find_humanoid_bone("Spine"))));
  EXPECT_FLOAT_EQ(static_cast<float>(s.bone_positions[0].x()), 0.1f);
  EXPECT_EQ(s.root_position, Vec3(1, 0, 0));
  // The root places the Hips: (Unity x 1 + 0.1) → ours x −1.1.
  auto rig = make_vmc_rig(s);
  ASSERT_TRUE(rig.ok());
  EXPECT_EQ(rig->skeleton.num_joints(), 2);
  EXPECT_EQ(rig->skeleton.name(1), "Spine");
  EXPECT_EQ(rig->skeleton.parent(1), 0);
  body::Pose pose = body::Pose::rest(rig->skeleton);
  vmc_pose(*rig, s, &pose);
  EXPECT_NEAR(pose.root_position.x(), -1.1, 1e-6);
  EXPECT_NEAR(pose.root_position.y(), 0.9, 1e-6);
}

TEST(VmcDecoder, MalformedDatagramsAreRefusedWhole) {
  const std::string good = sample();
  VmcState s;
  ASSERT_TRUE(decode_vmc_datagram(good.data(), good.size(), &s).ok());
  const VmcState before = s;
  auto refused = [&](const std::string& d, const std::string& why) {
    auto r = decode_vmc_datagram(d.data(), d.size(), &s);
    EXPECT_FALSE(r.ok()) << why;
    if (!r.ok()) {
      EXPECT_FALSE(r.status().message().empty());
    }
    EXPECT_EQ(s.bone_positions[0], before.bone_positions[0]) << why;  // unchanged
  };
  refused(sample(std::nanf(""), 1.0f), "NaN position");
  refused(sample(5000.0f, 1.0f), "position 5 km away");
  refused(sample(0.3f, 0.1f), "non-unit quaternion");
  refused(sample(0.3f, 1.0f, "f"), "OK as a float");
  refused(good.substr(0, good.size() - 4), "cut short");
  refused(good.substr(0, good.size() - 1), "not a multiple of 4");
  refused(std::string(16, '\0'), "zeros");
  refused("", "empty");
  std::string bad_size = good;
  bad_size[16] = '\x7f';  // the first element claims 2 GB
  refused(bad_size, "element size beyond the end");
  // Bundles in bundles: 8 deep is fine, 9 is refused.
  auto nested = [](int depth) {
    lo_bundle outer = lo_bundle_new(LO_TT_IMMEDIATE);
    lo_bundle at = outer;
    for (int k = 1; k < depth; ++k) {
      lo_bundle inner = lo_bundle_new(LO_TT_IMMEDIATE);
      lo_bundle_add_bundle(at, inner);
      at = inner;
    }
    lo_message ok = lo_message_new();
    lo_message_add_int32(ok, 1);
    lo_bundle_add_message(at, "/VMC/Ext/OK", ok);
    std::string out(lo_bundle_length(outer), '\0');
    lo_bundle_serialise(outer, out.data(), nullptr);
    lo_bundle_free_recursive(outer);
    return out;
  };
  const std::string eight = nested(8);
  EXPECT_TRUE(decode_vmc_datagram(eight.data(), eight.size(), &s).ok());
  const std::string nine = nested(9);
  auto deep = decode_vmc_datagram(nine.data(), nine.size(), &s);
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.status().message().find("nested too deep"), std::string::npos);
  // A lone message (not in a bundle) is fine.
  lo_message m = lo_message_new();
  lo_message_add_float(m, 3.5f);
  std::string lone(lo_message_length(m, "/VMC/Ext/T"), '\0');
  lo_message_serialise(m, "/VMC/Ext/T", lone.data(), nullptr);
  lo_message_free(m);
  auto t = decode_vmc_datagram(lone.data(), lone.size(), &s);
  ASSERT_TRUE(t.ok()) << t.status().to_string();
  EXPECT_FALSE(t->frame_end);
  EXPECT_DOUBLE_EQ(s.time_s, 3.5);
}

// Random bytes never crash and never half-apply (the fuzz target runs many more).
TEST(VmcDecoder, RandomBytesAreHarmless) {
  std::mt19937 rng(3);
  const std::string good = sample();
  for (int i = 0; i < 2000; ++i) {
    std::string d = good;
    for (int k = 0; k < 3; ++k) d[rng() % d.size()] = static_cast<char>(rng());
    VmcState s;
    auto r = decode_vmc_datagram(d.data(), d.size(), &s);
    if (!r.ok()) {
      EXPECT_FALSE(s.has_bone.any());
    }
    if (r.ok() && r->frame_end && s.has_bone.test(0)) {
      auto rig = make_vmc_rig(s);
      if (rig.ok()) {
        body::Pose p = body::Pose::rest(rig->skeleton);
        vmc_pose(*rig, s, &p);
      }
    }
  }
}

}  // namespace
}  // namespace hoi::srv
