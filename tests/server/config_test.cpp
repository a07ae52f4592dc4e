// room.yaml: the reference example parses, defaults hold, and every kind of mistake names its
// key path and position.
#include "server/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace hoi::srv {
namespace {

namespace fs = std::filesystem;

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("config_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "maps");
    std::ofstream(dir_ / "maps" / "a.hoimap") << "x";
    std::ofstream(dir_ / "chair.obj") << "v 0 0 0\n";
    std::ofstream(dir_ / "rig.token") << "0123456789abcdef0123\n";
    fs::create_directories(dir_ / "web");
  }
  void TearDown() override { fs::remove_all(dir_); }
  Result<RoomConfig> parse(const std::string& text) {
    return parse_room_config(text, dir_.string(), "room.yaml");
  }
  // The error message, or "" if it parsed.
  std::string error(const std::string& text) {
    auto r = parse(text);
    return r.ok() ? std::string() : r.status().message();
  }
  fs::path dir_;
};

constexpr char kFull[] = R"(room: lab
listen:
  ingest_tcp: 0.0.0.0:9000
  ingest_udp: "[::1]:9001"
  subscribe_tcp: 127.0.0.1:0
  http: ""
http: {web_root: web}
store: st
log: {level: debug, file: logs/hoi.log, max_files: 3}
threads: {io: 2, workers: 3}
objects:
  - id: chair
    mesh: chair.obj
    room_from_object: {position: [1, 0, 2], yaw_deg: 90}
pairs:
  - id: p1
    map: maps/a.hoimap
    target_object: chair
    source_object: remote chair
    capture_from_source: {position: [0, 0, 0.5]}
    preset: bike
    follow: 0.5
    contact_distance_m: 0.1
    smoothness: paper
    latest_frame_wins: false
performers:
  - {name: alice, pair: p1}
limits: {max_connections: 10, max_message_bytes: 2048, idle_timeout_s: 5, subscriber_queue: 8,
         performer_linger_s: 1, frame_queue: 16, max_performers: 4, send_buffer_bytes: 16384,
         max_connections_per_address: 3, max_frame_rate_hz: 90}
auth: {rig_token_file: rig.token}
jobs: {preprocess: chair.obj, time_limit_s: 60, nice: 5, max_queued: 2}
)";

TEST_F(ConfigTest, FullConfigParses) {
  auto r = parse(kFull);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  const RoomConfig& c = *r;
  EXPECT_EQ(c.room, "lab");
  EXPECT_TRUE(c.ingest_tcp.enabled);
  EXPECT_EQ(c.ingest_tcp.host, "0.0.0.0");
  EXPECT_EQ(c.ingest_tcp.port, 9000);
  EXPECT_EQ(c.ingest_udp.host, "::1");
  EXPECT_EQ(c.ingest_udp.to_string(), "[::1]:9001");
  EXPECT_EQ(c.subscribe_tcp.port, 0);
  EXPECT_FALSE(c.http.enabled);
  EXPECT_EQ(c.web_root, (dir_ / "web").string());
  EXPECT_EQ(c.store, (dir_ / "st").string());
  EXPECT_EQ(c.log.level, "debug");
  EXPECT_EQ(c.log.file, (dir_ / "logs" / "hoi.log").string());
  EXPECT_EQ(c.io_threads, 2);
  EXPECT_EQ(c.worker_threads, 3);
  ASSERT_EQ(c.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(c.objects[0].room_from_object.yaw_deg, 90);
  EXPECT_EQ(c.objects[0].room_from_object.position, Vec3(1, 0, 2));
  ASSERT_EQ(c.pairs.size(), 1u);
  const PairConfig& p = c.pairs[0];
  EXPECT_EQ(p.map, (dir_ / "maps" / "a.hoimap").string());
  EXPECT_EQ(p.preset, "bike");
  EXPECT_DOUBLE_EQ(p.follow, 0.5);
  EXPECT_EQ(p.smoothness, "paper");
  EXPECT_FALSE(p.latest_frame_wins);
  EXPECT_EQ(p.capture_from_source.position, Vec3(0, 0, 0.5));
  ASSERT_EQ(c.performers.size(), 1u);
  EXPECT_EQ(c.limits.max_message_bytes, 2048u);
  EXPECT_EQ(c.limits.send_buffer_bytes, 16384);
  EXPECT_EQ(c.limits.max_connections_per_address, 3);
  EXPECT_DOUBLE_EQ(c.limits.max_frame_rate_hz, 90);
  EXPECT_EQ(c.auth.rig_token_file, (dir_ / "rig.token").string());
  EXPECT_TRUE(c.auth.subscriber_token_file.empty());  // subscribers on loopback only
  EXPECT_EQ(c.jobs.preprocess, (dir_ / "chair.obj").string());
  EXPECT_DOUBLE_EQ(c.jobs.time_limit_s, 60);
  EXPECT_EQ(c.jobs.nice, 5);
  EXPECT_EQ(c.jobs.max_queued, 2);
  EXPECT_EQ(c.find_pair("p1"), &c.pairs[0]);
  EXPECT_EQ(c.find_object("nope"), nullptr);
}

TEST_F(ConfigTest, OpenAccessOffLoopbackNeedsAllowOpen) {
  EXPECT_EQ(error("listen: {ingest_tcp: 0.0.0.0:1, subscribe_tcp: 0.0.0.0:2, http: 0.0.0.0:3}\n"
                  "auth: {allow_open: true}\n"),
            "");
  EXPECT_EQ(error("listen: {ingest_tcp: 0.0.0.0:1, ingest_udp: \"\", http: \"\"}\nauth: "
                  "{rig_token_file: rig.token}\n"),
            "");
  EXPECT_EQ(error("listen: {ingest_tcp: \"[::1]:1\", subscribe_tcp: localhost:2}\n"), "");
}

TEST_F(ConfigTest, TlsNamesItsListeners) {
  auto r = parse("tls: {cert_file: chair.obj, key_file: chair.obj, listeners: [http]}\n");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->tls.on("http"));
  EXPECT_FALSE(r->tls.on("ingest_tcp"));
  r = parse("tls: {cert_file: chair.obj, key_file: chair.obj}\n");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->tls.on("ingest_tcp") && r->tls.on("subscribe_tcp") && r->tls.on("http"));
  EXPECT_FALSE(parse("")->tls.on("http"));
}

TEST_F(ConfigTest, EmptyConfigTakesDefaults) {
  auto r = parse("");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->ingest_tcp.port, 7400);
  EXPECT_EQ(r->ingest_udp.port, 7401);
  EXPECT_EQ(r->subscribe_tcp.port, 7402);
  EXPECT_EQ(r->http.port, 7480);
  EXPECT_EQ(r->ingest_tcp.host, "127.0.0.1");  // loopback unless told otherwise
  EXPECT_EQ(r->limits.max_connections, 256);
  EXPECT_TRUE(r->pairs.empty());
  EXPECT_TRUE(r->web_root.empty());  // the server then looks next to its executable
}

TEST_F(ConfigTest, MistakesNameTheKeyAndPosition) {
  struct Case {
    std::string text;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"rooom: x\n", {"room.yaml:1:1: rooom", "unknown key"}},
      {"listen: {ingest_tcp: 0.0.0.0:1}\n", {"auth.rig_token_file", "is required", "allow_open"}},
      {"listen: {subscribe_tcp: \"[::]:1\"}\n", {"auth.subscriber_token_file", "is required"}},
      {"auth: {rig_token_file: nope.token}\n", {"auth.rig_token_file", "does not exist"}},
      {"auth: {allow_open: maybe}\n", {"auth.allow_open", "true or false"}},
      {"auth: {admin_token: x}\n", {"auth.admin_token", "unknown key"}},
      {"jobs: {nice: 20}\n", {"jobs.nice", "[0, 19]"}},
      {"tls: {cert_file: chair.obj}\n", {"tls.key_file", "give both"}},
      {"tls: {cert_file: chair.obj, key_file: none.pem}\n", {"tls.key_file", "does not exist"}},
      {"tls: {cert_file: chair.obj, key_file: chair.obj, listeners: [ingest_udp]}\n",
       {"tls.listeners[0]", "must be"}},
      {"tls: {cert_file: chair.obj, key_file: chair.obj, listeners: http}\n",
       {"tls.listeners", "expected a list"}},
      {"jobs: {time_limit_s: 0}\n", {"jobs.time_limit_s"}},
      {"jobs: {preprocess: /no/such/tool}\n", {"jobs.preprocess", "does not exist"}},
      {"limits: {max_frame_rate_hz: -1}\n", {"limits.max_frame_rate_hz"}},
      {"listen:\n  ingest_tcp: 1.2.3.4\n", {"room.yaml:2:15: listen.ingest_tcp", "HOST:PORT"}},
      {"listen:\n  http: 127.0.0.1:70000\n", {"listen.http", "0..65535"}},
      {"threads: {io: many}\n", {"threads.io", "integer", "many"}},
      {"threads: {workers: -1}\n", {"threads.workers", "[0, 256]"}},
      {"log: {level: loud}\n", {"log.level", "trace, debug"}},
      {"objects: {id: x}\n", {"objects", "expected a list"}},
      {"objects:\n  - id: a\n  - id: a\n", {"room.yaml:3:9: objects[1].id", "twice"}},
      {"objects:\n  - id: a\n    mesh: missing.obj\n",
       {"room.yaml:3:11: objects[0].mesh", "missing.obj", "does not exist"}},
      {"objects:\n  - id: a\n    room_from_object: {position: [1, 2]}\n",
       {"objects[0].room_from_object.position", "[x, y, z]"}},
      {"pairs:\n  - id: p\n", {"pairs[0].map", "required"}},
      {"pairs:\n  - id: p\n    map: nope.hoimap\n",
       {"room.yaml:3:10: pairs[0].map", "does not exist"}},
      {"pairs:\n  - id: p\n    map: maps/a.hoimap\n    preset: boat\n",
       {"room.yaml:4:13: pairs[0].preset", "chair, bike"}},
      {"pairs:\n  - id: p\n    map: maps/a.hoimap\n    follow: 0\n", {"pairs[0].follow", "[0.001"}},
      {"pairs:\n  - id: p\n    map: maps/a.hoimap\n    target_object: ghost\n",
       {"pairs[0].target_object", "no object"}},
      {"pairs:\n  - id: p\n    map: maps/a.hoimap\n    latest_frame_wins: maybe\n",
       {"pairs[0].latest_frame_wins", "true or false"}},
      {"pairs:\n  - id: \"bad id\"\n    map: maps/a.hoimap\n", {"pairs[0].id", "[A-Za-z0-9_.-]"}},
      {"performers:\n  - {name: a, pair: none}\n", {"performers[0].pair", "no pair"}},
      {"limits: {max_message_bytes: 10}\n", {"limits.max_message_bytes", "[1024"}},
      {"limits: {idle: 3}\n", {"limits.idle", "unknown key", "idle_timeout_s"}},
      {"http: {root: web}\n", {"room.yaml:1:8: http.root", "unknown key", "web_root"}},
      {"http:\n  web_root: nowhere\n",
       {"room.yaml:2:13: http.web_root", "nowhere", "does not exist"}},
      {"http:\n  web_root: chair.obj\n", {"http.web_root", "does not exist"}},
      {"http: {web_root: [a]}\n", {"http.web_root", "a string"}},
      {"http: [web]\n", {"http", "expected a map"}},
      {"room: [1, 2\n", {"room.yaml:", "not valid YAML"}},  // YAML syntax error
      {"- a\n- b\n", {"room.yaml:1:1: expected a map", "a list of 2"}},
  };
  for (const Case& c : cases) {
    const std::string e = error(c.text);
    ASSERT_FALSE(e.empty()) << "accepted: " << c.text;
    EXPECT_EQ(e.rfind("room.yaml:", 0), 0u) << e;
    for (const std::string& want : c.expect) {
      EXPECT_NE(e.find(want), std::string::npos) << "'" << want << "' not in: " << e;
    }
  }
}

// The reader collects: every mistake of a file is reported at once, one per line, and a file
// whose only problems are missing files is not_found.
TEST_F(ConfigTest, EveryMistakeIsReportedAtOnce) {
  auto r = parse(
      "rooom: x\nthreads: {io: many}\npairs:\n  - id: p\n    map: nope.hoimap\n    preset: boat\n"
      "limits: {idle_timeout_s: -1}\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  const std::string e = r.status().message();
  std::vector<std::string> lines;
  std::stringstream ss(e);
  for (std::string line; std::getline(ss, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << e;
  EXPECT_EQ(lines[0].rfind("room.yaml:1:1: rooom: unknown key", 0), 0u) << e;
  EXPECT_EQ(lines[1].rfind("room.yaml:2:15: threads.io: expected an integer, got 'many'", 0), 0u)
      << e;
  EXPECT_EQ(lines[2].rfind("room.yaml:5:10: pairs[0].map: file '", 0), 0u) << e;
  EXPECT_EQ(
      lines[3].rfind("room.yaml:6:13: pairs[0].preset: must be one of chair, bike, hand-glass", 0),
      0u)
      << e;
  EXPECT_EQ(lines[4].rfind("room.yaml:7:26: limits.idle_timeout_s: must lie in [0.1, 86400]", 0),
            0u)
      << e;

  auto missing =
      parse("objects:\n  - {id: a, mesh: gone.obj}\npairs:\n  - {id: p, map: gone.hoimap}\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound) << missing.status().message();
  EXPECT_NE(missing.status().message().find("gone.obj"), std::string::npos);
  EXPECT_NE(missing.status().message().find("gone.hoimap"), std::string::npos);
}

TEST_F(ConfigTest, FilesAreCheckedOnlyWhenAsked) {
  const std::string text = "pairs:\n  - id: p\n    map: later.hoimap\n";
  EXPECT_FALSE(parse_room_config(text, dir_.string(), "r", true).ok());
  EXPECT_TRUE(parse_room_config(text, dir_.string(), "r", false).ok());
}

TEST_F(ConfigTest, EmbeddedDefaultParses) {
  auto r = parse_room_config(embedded_default_config("/tmp/s"), "/", "<embedded>", false);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->room, "demo");
  ASSERT_EQ(r->pairs.size(), 1u);
  EXPECT_EQ(r->pairs[0].map, "/tmp/s/demo/demo_chairs.hoimap");
  EXPECT_EQ(r->store, "/tmp/s");
}

TEST_F(ConfigTest, ReferenceExampleParses) {
  // config/room.yaml documents every field; it must stay valid.
  const fs::path example = fs::path(HOI_SOURCE_DIR) / "config" / "room.yaml";
  std::ifstream in(example);
  ASSERT_TRUE(in) << example;
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = parse_room_config(ss.str(), example.parent_path().string(), example.string(), false);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_FALSE(r->pairs.empty());
}

// VMC: inputs.vmc (off unless given; default port 39540) and outputs.vmc (default port 39539).
TEST_F(ConfigTest, VmcInputsAndOutputs) {
  auto off = parse("room: r\n");
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->vmc_input.listen.enabled);
  EXPECT_TRUE(off->vmc_receivers.empty());
  auto r = parse(R"(inputs:
  vmc:
    performers:
      - {name: phone, address: 192.168.1.20}
      - {name: cam, address: "::1", port: 39541}
outputs:
  vmc:
    - {host: 127.0.0.1, performer: phone}
    - {host: localhost, port: 40000, performer: cam}
)");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->vmc_input.listen.enabled);
  EXPECT_EQ(r->vmc_input.listen.host, "127.0.0.1");
  EXPECT_EQ(r->vmc_input.listen.port, 39540);
  ASSERT_EQ(r->vmc_input.performers.size(), 2u);
  EXPECT_EQ(r->vmc_input.performers[0].name, "phone");
  EXPECT_EQ(r->vmc_input.performers[0].address, "192.168.1.20");
  EXPECT_EQ(r->vmc_input.performers[0].port, 0);
  EXPECT_EQ(r->vmc_input.performers[1].port, 39541);
  ASSERT_EQ(r->vmc_receivers.size(), 2u);
  EXPECT_EQ(r->vmc_receivers[0].port, 39539);
  EXPECT_EQ(r->vmc_receivers[0].performer, "phone");
  EXPECT_EQ(r->vmc_receivers[1].host, "127.0.0.1");
  EXPECT_EQ(r->vmc_receivers[1].port, 40000);
  auto bound = parse(
      "inputs:\n  vmc: {host: 0.0.0.0, port: 0, performers: [{name: a, address: 10.0.0.2}]}\n");
  ASSERT_TRUE(bound.ok()) << bound.status().to_string();
  EXPECT_EQ(bound->vmc_input.listen.to_string(), "0.0.0.0:0");
}

TEST_F(ConfigTest, VmcMistakesNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"outputs:\n  vmc:\n    - {host: avatar.local, performer: a}\n",
       "outputs.vmc[0].host: must be an IP address"},
      {"outputs:\n  vmc:\n    - {host: 127.0.0.1}\n", "outputs.vmc[0].performer: is required"},
      {"outputs:\n  vmc:\n    - {performer: a}\n", "outputs.vmc[0].host: is required"},
      {"outputs:\n  vmc:\n    - {host: 127.0.0.1, port: 0, performer: a}\n", "outputs.vmc[0].port"},
      {"outputs:\n  vmc:\n    - {host: 127.0.0.1, performer: a, colour: red}\n",
       "outputs.vmc[0].colour"},
      {"outputs:\n  vmc:\n    - {host: 127.0.0.1, performer: a}\n    - {host: 127.0.0.1, "
       "performer: b}\n",
       "outputs.vmc[1]: receiver 127.0.0.1:39539 is listed twice"},
      {"outputs:\n  vmc: {host: 127.0.0.1}\n", "outputs.vmc: expected a list"},
      {"outputs: {osc: []}\n", "outputs.osc"},
      {"inputs:\n  vmc: {port: 39540}\n", "inputs.vmc.performers: is required"},
      {"inputs:\n  vmc: {port: 70000, performers: [{name: a, address: 10.0.0.1}]}\n",
       "inputs.vmc.port"},
      {"inputs:\n  vmc: {performers: [{name: a}]}\n",
       "inputs.vmc.performers[0].address: is required"},
      {"inputs:\n  vmc: {performers: [{name: a, address: phone}]}\n",
       "inputs.vmc.performers[0].address: must be an IP address"},
      {"inputs:\n  vmc: {performers: [{name: 'a b', address: 10.0.0.1}]}\n",
       "inputs.vmc.performers[0].name"},
      {"inputs:\n  vmc: {performers: [{address: 10.0.0.1}]}\n",
       "inputs.vmc.performers[0].name: is required"},
      {"inputs:\n  vmc: {performers: [{name: a, address: 10.0.0.1}, {name: b, address: "
       "10.0.0.1}]}\n",
       "inputs.vmc.performers[1]: sender 10.0.0.1 is also performer 'a'"},
      {"inputs:\n  vmc: {performers: [{name: a, address: 10.0.0.1}, {name: a, address: "
       "10.0.0.2}]}\n",
       "inputs.vmc.performers[1].name: performer 'a' is listed twice"},
      {"inputs:\n  vmc: {host: somewhere, performers: [{name: a, address: 10.0.0.1}]}\n",
       "inputs.vmc.host: must be an IP address"},
  };
  for (const auto& [text, want] : cases) {
    const std::string e = error(text);
    EXPECT_NE(e.find(want), std::string::npos) << "config:\n" << text << "error: " << e;
  }
  // Two senders on one address with distinct ports are two performers.
  EXPECT_EQ(error("inputs:\n  vmc: {performers: [{name: a, address: 10.0.0.1, port: 1}, {name: b, "
                  "address: 10.0.0.1, port: 2}]}\n"),
            "");
}

// ReloadConfig's typed diff: every fixed key is reported, TLS and the web root included; the
// live parts (objects, pairs, performers) are not restart keys but are what with_live_parts takes.
TEST(RestartRequired, NamesEveryFixedPartThatChanged) {
  const RoomConfig running;
  EXPECT_TRUE(restart_required(running, running).empty());
  const auto keys_after = [&](auto change) {
    RoomConfig fresh = running;
    change(&fresh);
    return restart_required(running, fresh);
  };
  using Keys = std::vector<std::string>;
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->tls.cert_file = "/etc/hoi/cert.pem"; }), Keys{"tls"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->tls.listeners = {"http"}; }), Keys{"tls"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->web_root = "/srv/web"; }), Keys{"http.web_root"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->http.port = 1; }), Keys{"listen"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->ingest_udp.enabled = false; }), Keys{"listen"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->limits.max_frame_rate_hz = 60; }), Keys{"limits"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->log.max_files = 2; }), Keys{"log"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->auth.allow_open = true; }), Keys{"auth"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->jobs.nice = 0; }), Keys{"jobs"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->worker_threads = 3; }), Keys{"threads"});
  EXPECT_EQ(keys_after([](RoomConfig* c) { c->vmc_input.listen.enabled = true; }),
            Keys{"inputs.vmc"});
  // outputs.vmc is live: not a restart key, and a reload takes it.
  EXPECT_TRUE(keys_after([](RoomConfig* c) {
                c->vmc_receivers.push_back({"127.0.0.1", 39539, "alice"});
              }).empty());
  EXPECT_EQ(keys_after([](RoomConfig* c) {
              c->room = "other";
              c->store = "/elsewhere";
              c->tls.key_file = "k.pem";
            }),
            (Keys{"room", "store", "tls"}));

  RoomConfig moved = running;
  ObjectConfig chair;
  chair.id = "chair";
  chair.room_from_object.position = Vec3(1, 0, 0);
  moved.objects.push_back(chair);
  moved.performers.push_back({"alice", "p"});
  moved.limits.idle_timeout_s = 5;
  EXPECT_EQ(restart_required(running, moved), Keys{"limits"});
  const RoomConfig served = with_live_parts(running, moved);
  EXPECT_EQ(served.objects, moved.objects);
  EXPECT_EQ(served.performers, moved.performers);
  RoomConfig receivers = running;
  receivers.vmc_receivers.push_back({"10.0.0.5", 39539, "alice"});
  EXPECT_EQ(with_live_parts(running, receivers).vmc_receivers, receivers.vmc_receivers);
  EXPECT_EQ(served.limits, running.limits);  // waits for a restart
  // Equality is field by field: a moved object is a different config.
  RoomConfig nudged = served;
  nudged.objects[0].room_from_object.position.z() = 1e-9;
  EXPECT_FALSE(nudged == served);
}

}  // namespace
}  // namespace hoi::srv
