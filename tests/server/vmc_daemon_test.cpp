// VMC against third-party peers: the real hoi-serverd on loopback, liblo-tools' oscdump reading
// our output and oscsend (and recorded bundles replayed over UDP) driving our input. The tests
// skip (with the reason) when liblo-tools is not installed; scripts/setup.sh installs it.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/assets/sit_motion.h"
#include "core/body/humanoid.h"
#include "core/body/joint_map.h"
#include "server/vmc_decoder.h"
#include "server/vmc_encoder.h"
#include "tests/server/daemon_harness.h"
#include "tests/server/stream_helpers.h"

namespace hoi::test {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;

bool have(const char* tool) { return tool[0] != '\0' && std::filesystem::exists(tool); }

// One OSC message as oscdump prints it: "<time tag> <path> <types> <args...>".
struct OscLine {
  std::string path, types, name;
  std::vector<double> floats;
  std::vector<int> ints;
};

std::vector<OscLine> read_oscdump(const std::string& file) {
  std::vector<OscLine> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tt;
    OscLine l;
    if (!(ss >> tt >> l.path >> l.types)) continue;
    if (l.path.empty() || l.path[0] != '/') continue;
    for (const char t : l.types) {
      if (t == 'f') {
        double v = 0;
        ss >> v;
        l.floats.push_back(v);
      } else if (t == 'i') {
        int v = 0;
        ss >> v;
        l.ints.push_back(v);
      } else if (t == 's') {
        std::string s;
        ss >> s;
        if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
        l.name = s;
      }
    }
    out.push_back(l);
  }
  return out;
}

// The VMC bundles in oscdump's output: from each /VMC/Ext/Root/Pos to the next /VMC/Ext/T.
std::vector<std::vector<OscLine>> bundles_of(const std::vector<OscLine>& lines) {
  std::vector<std::vector<OscLine>> out;
  std::vector<OscLine> cur;
  for (const OscLine& l : lines) {
    if (l.path == "/VMC/Ext/Root/Pos") cur.clear();
    cur.push_back(l);
    if (l.path == "/VMC/Ext/T" && cur.front().path == "/VMC/Ext/Root/Pos") {
      out.push_back(cur);
      cur.clear();
    }
  }
  return out;
}

std::size_t count_of(const std::string& file, const std::string& path) {
  std::size_t n = 0;
  for (const OscLine& l : read_oscdump(file)) n += l.path == path ? 1 : 0;
  return n;
}

// A port the kernel just handed out (oscdump takes a number, not 0; the race with another
// process taking it in between is what the readiness probe below would catch).
std::uint16_t free_udp_port() {
  asio::io_context io;
  udp::socket s(io, udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

// An OSC message (built by liblo) with one int argument.
std::string osc_int_message(const char* path, int value) {
  lo_message m = lo_message_new();
  lo_message_add_int32(m, value);
  std::string out(lo_message_length(m, path), '\0');
  lo_message_serialise(m, path, out.data(), nullptr);
  lo_message_free(m);
  return out;
}

struct UdpSender {
  asio::io_context io;
  udp::socket socket;
  explicit UdpSender(const std::string& from = "127.0.0.1")
      : socket(io, udp::endpoint(asio::ip::make_address(from), 0)) {}
  void send(const std::string& bytes, std::uint16_t port) {
    socket.send_to(asio::buffer(bytes), udp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  }
};

// oscdump on a loopback port, ready once it has printed our probe.
struct Oscdump {
  std::uint16_t port = 0;
  std::string log;
  srv::ChildProcess child;
  bool start(const std::string& dir) {
    port = free_udp_port();
    log = dir + "/oscdump.log";
    child = spawn_process({HOI_OSCDUMP_BIN, "-L", std::to_string(port)}, log);
    UdpSender probe;
    const std::string bytes = osc_int_message("/probe", 7);
    return wait_until(
        [&] {
          probe.send(bytes, port);
          return count_of(log, "/probe") > 0;
        },
        10.0, 0.05);
  }
};

std::string test_dir(const std::string& name) {
  std::string d = std::filesystem::temp_directory_path().string() + "/hoi-vmc-" + name + "-" +
                  std::to_string(::getpid());
  std::filesystem::create_directories(d);
  return d;
}

double quat_distance(const std::vector<double>& a, const std::vector<double>& b, std::size_t at) {
  double plus = 0, minus = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    plus = std::max(plus, std::abs(a[at + k] - b[at + k]));
    minus = std::max(minus, std::abs(a[at + k] + b[at + k]));
  }
  return std::min(plus, minus);
}

// Our output, decoded by oscdump: addresses, type tags and names as VMC has them, and the values
// of the poses the daemon sent its subscribers, mirrored into Unity's frame.
TEST(Daemon, VmcOutputDecodesInOscdump) {
  if (!have(HOI_OSCDUMP_BIN)) GTEST_SKIP() << "oscdump (liblo-tools) is not installed";
  Oscdump dump;
  ASSERT_TRUE(dump.start(test_dir("out"))) << "oscdump did not start";
  auto d = Daemon::start("vmc_out", pair_yaml(/*latest_frame_wins=*/false) +
                                        "outputs:\n  vmc:\n    - {host: 127.0.0.1, port: " +
                                        std::to_string(dump.port) + ", performer: alice}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"), {"alice"});
  ASSERT_NE(sub, nullptr);
  ASSERT_TRUE((*d)->wait_metric("hoi_subscribers", 1));
  auto r = rig(**d, "alice");
  ASSERT_NE(r, nullptr);
  constexpr std::size_t kFrames = 20;
  for (std::size_t i = 0; i < kFrames; ++i) ASSERT_TRUE(send_frame(r.get(), 3 * i, i + 1).ok());
  std::vector<hoi::v1::AvatarPose> poses;
  Envelope e;
  while (poses.size() < kFrames &&
         receive_until(sub.get(), &e, [](const Envelope& x) { return x.has_pose(); })) {
    poses.push_back(e.pose());
  }
  ASSERT_EQ(poses.size(), kFrames);
  ASSERT_TRUE((*d)->wait_metric("hoi_vmc_bundles_sent_total", kFrames));
  ASSERT_TRUE(wait_until([&] { return count_of(dump.log, "/VMC/Ext/T") >= kFrames; }, 20.0))
      << "oscdump printed " << count_of(dump.log, "/VMC/Ext/T") << " bundles";
  const auto bundles = bundles_of(read_oscdump(dump.log));
  ASSERT_EQ(bundles.size(), kFrames);
  double last_t = -1;
  for (std::size_t k = 0; k < kFrames; ++k) {
    const auto& b = bundles[k];
    ASSERT_EQ(b.size(), 1u + 22u + 2u) << "bundle " << k;
    EXPECT_EQ(b[0].types, "sfffffff");
    EXPECT_EQ(b[0].name, "root");
    EXPECT_EQ(b[0].floats, (std::vector<double>{0, 0, 0, 0, 0, 0, 1}));
    std::set<std::string> names;
    for (std::size_t i = 1; i <= 22; ++i) {
      EXPECT_EQ(b[i].path, "/VMC/Ext/Bone/Pos");
      EXPECT_EQ(b[i].types, "sfffffff");
      ASSERT_EQ(b[i].floats.size(), 7u);
      EXPECT_GE(body::find_humanoid_bone(b[i].name), 0) << b[i].name;
      names.insert(b[i].name);
      const double n2 = b[i].floats[3] * b[i].floats[3] + b[i].floats[4] * b[i].floats[4] +
                        b[i].floats[5] * b[i].floats[5] + b[i].floats[6] * b[i].floats[6];
      EXPECT_NEAR(n2, 1.0, 1e-4);
    }
    EXPECT_EQ(names.size(), 22u);
    for (const char* want :
         {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head", "LeftShoulder", "LeftUpperArm",
          "LeftLowerArm", "LeftHand", "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes"}) {
      EXPECT_EQ(names.count(want), 1u) << want;
    }
    EXPECT_EQ(b[23].path, "/VMC/Ext/OK");
    EXPECT_EQ(b[23].types, "i");
    EXPECT_EQ(b[23].ints, std::vector<int>{1});
    EXPECT_EQ(b[24].path, "/VMC/Ext/T");
    EXPECT_EQ(b[24].types, "f");
    EXPECT_GE(b[24].floats[0], last_t);
    last_t = b[24].floats[0];
    // The Hips: the pose's root and root rotation, x mirrored (body::unity_from_ours).
    const hoi::v1::AvatarPose& p = poses[k];
    ASSERT_EQ(b[1].name, "Hips");
    EXPECT_NEAR(b[1].floats[0], -p.root_position_m(0), 2e-6);
    EXPECT_NEAR(b[1].floats[1], p.root_position_m(1), 2e-6);
    EXPECT_NEAR(b[1].floats[2], p.root_position_m(2), 2e-6);
    const std::vector<double> want_q = {0,
                                        0,
                                        0,
                                        p.local_rotations(0),
                                        -p.local_rotations(1),
                                        -p.local_rotations(2),
                                        p.local_rotations(3)};
    EXPECT_LT(quat_distance(b[1].floats, want_q, 3), 2e-6) << "bundle " << k;
  }
  EXPECT_EQ((*d)->metric("hoi_vmc_send_errors_total"), 0.0);
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// The sit-down as a VMC sender's bundle stream (built with liblo by our encoder, from the SMPL
// body's poses), every `step`-th frame.
std::vector<std::string> recorded_vmc_stream(std::size_t frames, std::size_t step) {
  const body::Motion m = assets::make_sit_down_motion();
  auto roles = body::make_smpl_joint_map(m.skeleton, "auto");
  auto enc = srv::VmcEncoder::create(m.skeleton, *roles);
  EXPECT_TRUE(enc.ok());
  body::FkState fk;
  fk.resize(m.skeleton.num_joints());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < frames; ++i) {
    body::forward_kinematics(m.skeleton, m.frames[(i * step) % m.frames.size()], &fk);
    out.emplace_back((*enc)->encode(fk, 0.1 * static_cast<double>(i)));
  }
  return out;
}

// VMC in → the daemon on the identity map → VMC out: every bone comes back as it went in.
TEST(Daemon, VmcInThroughIdentityMapOutReproducesTheBones) {
  if (!have(HOI_OSCDUMP_BIN)) GTEST_SKIP() << "oscdump (liblo-tools) is not installed";
  const TestAssets& a = test_assets();
  Oscdump dump;
  ASSERT_TRUE(dump.start(test_dir("identity"))) << "oscdump did not start";
  const std::string yaml =
      "room: test\nobjects:\n  - id: here\npairs:\n  - id: same\n    map: " + a.identity_map +
      "\n    target_object: here\n    latest_frame_wins: false\n"
      "inputs:\n  vmc:\n    host: 127.0.0.1\n    port: 0\n    performers:\n"
      "      - {name: phone, address: 127.0.0.1}\n"
      "outputs:\n  vmc:\n    - {host: 127.0.0.1, port: " +
      std::to_string(dump.port) + ", performer: phone}\n";
  auto d = Daemon::start("vmc_identity", yaml);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::uint16_t vmc_port = (*d)->port("ingest_vmc");
  const auto stream = recorded_vmc_stream(12, 9);
  UdpSender sender;
  // The first complete frame makes the performer (on the worker pool); until it exists, frames
  // are dropped as early. Every datagram sent is then accounted for (early or in), so none is
  // still on its way when the frame-by-frame part starts.
  double sent = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        sender.send(stream[0], vmc_port);
        sent += 1;
        return (*d)->metric("hoi_vmc_frames_in_total") >= 1;
      },
      30.0, 0.05))
      << (*d)->log();
  ASSERT_TRUE(wait_until(
      [&] {
        return (*d)->metric("hoi_drops_total{reason=\"early\"}") +
                   (*d)->metric("hoi_vmc_frames_in_total") ==
               sent;
      },
      20.0));
  // Frame by frame, each solved before the next goes: every input has its output, in order.
  ASSERT_TRUE(wait_until(
      [&] {
        return (*d)->metric("hoi_frames_solved_total") == (*d)->metric("hoi_vmc_frames_in_total");
      },
      20.0));
  double solved = (*d)->metric("hoi_frames_solved_total");
  for (std::size_t i = 1; i < stream.size(); ++i) {
    sender.send(stream[i], vmc_port);
    ASSERT_TRUE((*d)->wait_metric("hoi_frames_solved_total", solved + 1)) << "frame " << i;
    solved += 1;
  }
  const auto total = static_cast<std::size_t>(solved);
  ASSERT_TRUE(wait_until([&] { return count_of(dump.log, "/VMC/Ext/T") >= total; }, 20.0));
  const auto bundles = bundles_of(read_oscdump(dump.log));
  ASSERT_EQ(bundles.size(), total);
  const std::size_t first = total - (stream.size() - 1);  // the output of stream[1]
  double worst_position = 0, worst_rotation = 0;
  for (std::size_t i = 1; i < stream.size(); ++i) {
    srv::VmcState in;
    ASSERT_TRUE(srv::decode_vmc_datagram(stream[i].data(), stream[i].size(), &in).ok());
    const auto& out = bundles[first + i - 1];
    ASSERT_EQ(out.size(), 25u);
    for (std::size_t k = 1; k <= 22; ++k) {
      const int b = body::find_humanoid_bone(out[k].name);
      ASSERT_GE(b, 0);
      ASSERT_TRUE(in.has_bone.test(static_cast<std::size_t>(b))) << out[k].name;
      const Vec3& p = in.bone_positions[static_cast<std::size_t>(b)];
      const Eigen::Quaterniond& q = in.bone_rotations[static_cast<std::size_t>(b)];
      const std::vector<double> want = {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
      for (std::size_t c = 0; c < 3; ++c) {
        worst_position = std::max(worst_position, std::abs(out[k].floats[c] - want[c]));
      }
      worst_rotation = std::max(worst_rotation, quat_distance(out[k].floats, want, 3));
    }
  }
  // oscdump prints six decimals; the solver reproduces the identity within 1e-6 m.
  EXPECT_LT(worst_position, 1e-5);
  EXPECT_LT(worst_rotation, 1e-5);
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"vmc_malformed\"}"), 0.0);
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// oscsend, one message per datagram from a new port each time (as a sender that spreads a frame
// over datagrams): the bones, then OK, make a performer with the humanoid's skeleton. Datagrams
// from an address no inputs.vmc performer has, and malformed ones, are counted and dropped.
TEST(Daemon, VmcOscsendDrivesAPerformerAndStrangersAreDropped) {
  if (!have(HOI_OSCSEND_BIN)) GTEST_SKIP() << "oscsend (liblo-tools) is not installed";
  auto d = Daemon::start(
      "vmc_oscsend",
      pair_yaml(/*latest_frame_wins=*/true) +
          "inputs:\n  vmc: {port: 0, performers: [{name: phone, address: 127.0.0.1}]}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string port = std::to_string((*d)->port("ingest_vmc"));
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"), {"phone"});
  ASSERT_NE(sub, nullptr);
  // The SMPL body at rest, in Unity's frame, as a sender's bones.
  const body::Skeleton s = body::smpl_skeleton();
  const std::string dir = (*d)->dir();
  for (int j = 0; j < s.num_joints(); ++j) {
    const Vec3 p = body::unity_from_ours(j == 0 ? Vec3(0, 0.93, 0) : s.offset(j));
    const std::string bone(
        body::humanoid_bone_name(body::humanoid_bone_of_role(static_cast<body::Smpl>(j))));
    ASSERT_EQ(run_process({HOI_OSCSEND_BIN, "127.0.0.1", port, "/VMC/Ext/Bone/Pos", "sfffffff",
                           bone, std::to_string(p.x()), std::to_string(p.y()),
                           std::to_string(p.z()), "0", "0", "0", "1"},
                          10, dir + "/oscsend.log"),
              0);
  }
  ASSERT_TRUE(wait_until(
      [&] {
        run_process({HOI_OSCSEND_BIN, "127.0.0.1", port, "/VMC/Ext/OK", "i", "1"}, 10,
                    dir + "/oscsend.log");
        return (*d)->metric("hoi_vmc_frames_in_total") >= 1;
      },
      30.0, 0.1))
      << (*d)->log();
  ASSERT_TRUE((*d)->wait_metric("hoi_frames_solved_total", 1));
  Envelope e;
  ASSERT_TRUE(receive_until(sub.get(), &e, [](const Envelope& x) {
    return x.has_performer_info() && x.performer_info().performer() == "phone";
  }));
  const auto& sk = e.performer_info().skeleton();
  ASSERT_EQ(sk.names_size(), 22);
  EXPECT_EQ(sk.names(0), "Hips");
  EXPECT_EQ(sk.names(1), "LeftUpperLeg");  // Unity's hierarchy order, depth first
  ASSERT_TRUE(receive_until(sub.get(), &e, [](const Envelope& x) { return x.has_pose(); }));
  EXPECT_EQ(e.pose().local_rotations_size(), 4 * 22);

  // A stranger on another loopback address; then garbage from the performer's own address.
  UdpSender stranger("127.0.0.3");
  const std::string ok = osc_int_message("/VMC/Ext/OK", 1);
  stranger.send(ok, (*d)->port("ingest_vmc"));
  EXPECT_TRUE((*d)->wait_metric("hoi_drops_total{reason=\"vmc_unknown_source\"}", 1));
  UdpSender own;
  own.send(std::string("#bundle\0\0\0\0\0\0\0\0\1\0\0\0\x40garbage!", 28),
           (*d)->port("ingest_vmc"));
  own.send(ok.substr(0, ok.size() - 4), (*d)->port("ingest_vmc"));
  EXPECT_TRUE((*d)->wait_metric("hoi_drops_total{reason=\"vmc_malformed\"}", 2));
  EXPECT_TRUE((*d)->alive());
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One admin RPC call with a JSON body.
HttpResponse admin(const Daemon& d, const std::string& method, const std::string& json = "{}") {
  std::string token = read_text(d.dir() + "/store/admin.token");
  while (!token.empty() && token.back() == '\n') token.pop_back();
  return http_call(d.endpoint("http"), "POST", "/twirp/hoi.v1.Admin/" + method,
                   {"Content-Type: application/json", "Authorization: Bearer " + token}, json);
}
int reload_config(const Daemon& d) { return admin(d, "ReloadConfig").status; }

// outputs.vmc is live: ReloadConfig adds a receiver while the daemon serves, and removes it.
TEST(Daemon, VmcReceiversFollowReloadConfig) {
  if (!have(HOI_OSCDUMP_BIN)) GTEST_SKIP() << "oscdump (liblo-tools) is not installed";
  Oscdump dump;
  ASSERT_TRUE(dump.start(test_dir("reload"))) << "oscdump did not start";
  auto d = Daemon::start("vmc_reload", pair_yaml(/*latest_frame_wins=*/false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string path = (*d)->dir() + "/room.yaml";
  const std::string original = read_text(path);
  auto r = rig(**d, "alice");
  ASSERT_NE(r, nullptr);
  std::uint64_t seq = 0;
  auto send_and_solve = [&](int n) {
    const double solved = (*d)->metric("hoi_frames_solved_total");
    for (int i = 0; i < n; ++i, ++seq) EXPECT_TRUE(send_frame(r.get(), seq, seq + 1).ok());
    return (*d)->wait_metric("hoi_frames_solved_total", solved + n);
  };
  ASSERT_TRUE(send_and_solve(3));
  EXPECT_EQ((*d)->metric("hoi_vmc_bundles_sent_total"), 0.0);  // no receiver yet

  std::ofstream(path, std::ios::trunc)
      << original << "outputs:\n  vmc:\n    - {host: 127.0.0.1, port: " << dump.port
      << ", performer: alice}\n";
  ASSERT_EQ(reload_config(**d), 200);
  ASSERT_TRUE(send_and_solve(4));
  ASSERT_TRUE((*d)->wait_metric("hoi_vmc_bundles_sent_total", 4));
  ASSERT_TRUE(wait_until([&] { return count_of(dump.log, "/VMC/Ext/OK") >= 4; }, 20.0));
  EXPECT_EQ(bundles_of(read_oscdump(dump.log)).size(), 4u);

  std::ofstream(path, std::ios::trunc) << original;
  ASSERT_EQ(reload_config(**d), 200);
  ASSERT_TRUE(send_and_solve(3));
  EXPECT_EQ((*d)->metric("hoi_vmc_bundles_sent_total"), 4.0);  // removed: nothing more sent
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

// The admin RPC adds and removes receivers of the running daemon; bad requests are refused with
// the field named; ReloadConfig goes back to room.yaml's list.
TEST(Daemon, VmcReceiversOverTheAdminRpc) {
  if (!have(HOI_OSCDUMP_BIN)) GTEST_SKIP() << "oscdump (liblo-tools) is not installed";
  Oscdump dump;
  ASSERT_TRUE(dump.start(test_dir("rpc"))) << "oscdump did not start";
  auto d = Daemon::start("vmc_rpc", pair_yaml(/*latest_frame_wins=*/false));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto r = rig(**d, "alice");
  ASSERT_NE(r, nullptr);
  std::uint64_t seq = 0;
  auto send_and_solve = [&](int n) {
    const double solved = (*d)->metric("hoi_frames_solved_total");
    for (int i = 0; i < n; ++i, ++seq) EXPECT_TRUE(send_frame(r.get(), seq, seq + 1).ok());
    return (*d)->wait_metric("hoi_frames_solved_total", solved + n);
  };
  const std::string receiver = R"({"receiver": {"host": "127.0.0.1", "port": )" +
                               std::to_string(dump.port) + R"(, "performer": "alice"}})";
  HttpResponse res = admin(**d, "AddVmcReceiver", receiver);
  ASSERT_EQ(res.status, 200) << res.body;
  EXPECT_NE(res.body.find("\"alice\""), std::string::npos) << res.body;
  EXPECT_EQ(admin(**d, "AddVmcReceiver", receiver).status, 409);  // already there
  res = admin(**d, "AddVmcReceiver", R"({"receiver": {"host": "avatar.local", "performer": "a"}})");
  EXPECT_EQ(res.status, 400);
  EXPECT_NE(res.body.find("host"), std::string::npos) << res.body;
  res = admin(**d, "AddVmcReceiver",
              R"({"receiver": {"host": "127.0.0.1", "port": 70000, "performer": "a"}})");
  EXPECT_EQ(res.status, 400);
  EXPECT_NE(res.body.find("port"), std::string::npos) << res.body;
  res = admin(**d, "AddVmcReceiver", R"({"receiver": {"host": "127.0.0.1", "performer": "a b"}})");
  EXPECT_EQ(res.status, 400);
  EXPECT_NE(res.body.find("performer"), std::string::npos) << res.body;
  res = admin(**d, "ListVmcReceivers");
  ASSERT_EQ(res.status, 200);
  EXPECT_NE(res.body.find(std::to_string(dump.port)), std::string::npos) << res.body;

  ASSERT_TRUE(send_and_solve(3));
  ASSERT_TRUE((*d)->wait_metric("hoi_vmc_bundles_sent_total", 3));
  ASSERT_TRUE(wait_until([&] { return count_of(dump.log, "/VMC/Ext/OK") >= 3; }, 20.0));

  const std::string key = R"({"host": "127.0.0.1", "port": )" + std::to_string(dump.port) + "}";
  EXPECT_EQ(admin(**d, "RemoveVmcReceiver", key).status, 200);
  EXPECT_EQ(admin(**d, "RemoveVmcReceiver", key).status, 404);
  ASSERT_TRUE(send_and_solve(3));
  EXPECT_EQ((*d)->metric("hoi_vmc_bundles_sent_total"), 3.0);

  // Added again, then ReloadConfig: room.yaml (which lists none) is the list again.
  ASSERT_EQ(admin(**d, "AddVmcReceiver", receiver).status, 200);
  ASSERT_EQ(reload_config(**d), 200);
  res = admin(**d, "ListVmcReceivers");
  EXPECT_EQ(res.body.find(std::to_string(dump.port)), std::string::npos) << res.body;
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

}  // namespace
}  // namespace hoi::test
