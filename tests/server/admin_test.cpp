// Integration tests of the admin RPC, the store, background jobs, access control and limits:
// the real hoi-serverd (and hoi-preprocess as its job child) over loopback. Waits are on
// events with deadlines.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "hoi/v1/admin.pb.h"
#include "hoi/v1/web.pb.h"
#include "tests/server/daemon_harness.h"
#include "tests/server/stream_helpers.h"

namespace hoi::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string admin_token(const Daemon& d) {
  std::string t = read_file(d.dir() + "/store/admin.token");
  while (!t.empty() && t.back() == '\n') t.pop_back();
  return t;
}

// One admin call with a JSON body; the response (body is JSON).
HttpResponse call(const Daemon& d, const std::string& method, const std::string& json,
                  const std::string& token) {
  std::vector<std::string> headers = {"Content-Type: application/json"};
  if (!token.empty()) headers.push_back("Authorization: Bearer " + token);
  return http_call(d.endpoint("http"), "POST", "/twirp/hoi.v1.Admin/" + method, headers, json);
}
HttpResponse call(const Daemon& d, const std::string& method, const std::string& json = "{}") {
  return call(d, method, json, admin_token(d));
}

template <class M>
M parse(const HttpResponse& r) {
  M m;
  const auto st = google::protobuf::util::JsonStringToMessage(r.body, &m);
  EXPECT_TRUE(st.ok()) << r.body;
  return m;
}

// The Twirp error code of a response ("" if none).
std::string twirp_code(const HttpResponse& r) {
  hoi::v1::TwirpError e;
  if (!google::protobuf::util::JsonStringToMessage(r.body, &e).ok()) return "";
  return e.code();
}

std::string register_json(const std::string& id, const std::string& map,
                          const std::string& extra = "") {
  return R"({"pair_id":")" + id + R"(","map_path":")" + map + R"(","target_object":"local_chair")" +
         extra + "}";
}

hoi::v1::Job get_job(const Daemon& d, const std::string& id) {
  const HttpResponse r = call(d, "GetJob", R"({"job_id":")" + id + "\"}");
  EXPECT_EQ(r.status, 200) << r.body;
  return parse<hoi::v1::Job>(r);
}

bool finished(const hoi::v1::Job& job) {
  return job.state() == hoi::v1::Job::SUCCEEDED || job.state() == hoi::v1::Job::FAILED ||
         job.state() == hoi::v1::Job::CANCELLED;
}

hoi::v1::Job wait_job(const Daemon& d, const std::string& id, double timeout_s = 120) {
  hoi::v1::Job job;
  if (!wait_until([&] { return finished(job = get_job(d, id)); }, timeout_s)) {
    ADD_FAILURE() << "job " << id << " did not finish: " << job.DebugString();
  }
  return job;
}

std::set<std::string> pair_ids(const Daemon& d) {
  std::set<std::string> out;
  const auto list = parse<hoi::v1::ListPairsResponse>(call(d, "ListPairs"));
  for (const auto& p : list.pairs()) out.insert(p.pair_id());
  return out;
}

// A pair spec of two copies of the template chair at coarse settings (a few seconds).
std::string write_template_spec(const std::string& dir) {
  fs::create_directories(dir);
  const std::string bin = HOI_PREPROCESS_BIN;
  EXPECT_EQ(
      run_process({bin, "template", "chair", "--out", dir + "/a.obj", "--resolution", "1"}, 60), 0);
  EXPECT_EQ(
      run_process({bin, "template", "chair", "--out", dir + "/b.obj", "--resolution", "1"}, 60), 0);
  std::ofstream(dir + "/pair.yaml") << "version: 1\nsource: {mesh: a.obj, units: 1, up: y}\n"
                                       "target: {mesh: b.obj, units: 1, up: y}\nfloor: true\n"
                                       "clean: {resolution: 24, target_vertices: 400}\n"
                                       // 4 cm voxels leave the seats about 2 cm from the raw
                                       // chairs: the fidelity bound follows the coarse voxels.
                                       "max_contact_p95_m: 0.04\n"
                                       "map: {quality: 1.6, untangle_time_limit_s: 20}\n";
  return dir + "/pair.yaml";
}

// Streams `n` frames at about `hz` on a rig connection.
void stream_frames(StreamClient* c, std::size_t n, double hz, std::uint64_t first_seq = 1) {
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(send_frame(c, i, first_seq + i).ok());
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(1e6 / hz)));
  }
}

TEST(Admin, EveryCallNeedsTheAdminToken) {
  auto d = Daemon::start("admin_auth", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string token = admin_token(**d);
  ASSERT_GE(token.size(), 32u);
  struct stat st {};
  ASSERT_EQ(::stat(((*d)->dir() + "/store/admin.token").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  for (const char* method :
       {"ListPairs", "RegisterPair", "RemovePair", "GetJob", "ReloadConfig", "Nope"}) {
    for (const std::string& wrong : std::vector<std::string>{
             std::string(), token.substr(1), token + "x", std::string(token.size(), 'a')}) {
      const HttpResponse r = call(**d, method, "{}", wrong);
      EXPECT_EQ(r.status, 401) << method;
      EXPECT_EQ(twirp_code(r), "unauthenticated") << r.body;
      EXPECT_EQ(r.content_type, "application/json");
    }
  }
  // Basic instead of Bearer, and a lower-case scheme: refused too.
  auto r = http_call((*d)->endpoint("http"), "POST", "/twirp/hoi.v1.Admin/ListPairs",
                     {"Content-Type: application/json", "Authorization: Basic " + token}, "{}");
  EXPECT_EQ(r.status, 401);
  EXPECT_GE((*d)->metric("hoi_auth_failures_total"), 25);
  EXPECT_EQ(call(**d, "ListPairs").status, 200);
  // The token is never logged; its path is.
  const std::string log = (*d)->log();
  EXPECT_EQ(log.find(token), std::string::npos);
  EXPECT_NE(log.find("admin.token"), std::string::npos);
}

TEST(Admin, RegisterListGetRemoveInJsonAndProtobuf) {
  auto d = Daemon::start("admin_crud", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const TestAssets& a = test_assets();
  HttpResponse r =
      call(**d, "RegisterPair", register_json("reg1", a.identity_map, R"(,"preset":"chair")"));
  ASSERT_EQ(r.status, 200) << r.body;
  const auto reg = parse<hoi::v1::RegisterPairResponse>(r);
  EXPECT_EQ(reg.pair().pair_id(), "reg1");
  EXPECT_EQ(reg.pair().origin(), "registry");
  EXPECT_EQ(reg.pair().map_sha256().size(), 64u);
  EXPECT_GT(reg.pair().map_tets(), 0u);
  EXPECT_TRUE(fs::exists((*d)->dir() + "/store/maps/" + reg.pair().map_sha256() + ".hoimap"));
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "reg1"}));

  // The same call in binary protobuf.
  hoi::v1::GetPairRequest get;
  get.set_pair_id("reg1");
  r = http_call((*d)->endpoint("http"), "POST", "/twirp/hoi.v1.Admin/GetPair",
                {"Content-Type: application/protobuf", "Authorization: Bearer " + admin_token(**d)},
                get.SerializeAsString());
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/protobuf");
  hoi::v1::Pair pair;
  ASSERT_TRUE(pair.ParseFromString(r.body));
  EXPECT_EQ(pair.map_sha256(), reg.pair().map_sha256());

  // Mistakes, each with its Twirp code.
  struct Case {
    std::string method, body, code;
    int status;
  };
  const std::vector<Case> cases = {
      {"RegisterPair", register_json("reg1", a.identity_map), "already_exists", 409},
      {"RegisterPair", register_json("chairs", a.identity_map, R"(,"replace":true)"),
       "failed_precondition", 412},
      {"RegisterPair", register_json("bad id!", a.identity_map), "invalid_argument", 400},
      {"RegisterPair", register_json("x", "relative.hoimap"), "invalid_argument", 400},
      {"RegisterPair", register_json("x", "/no/such/file.hoimap"), "not_found", 404},
      {"RegisterPair", register_json("x", a.local_chair), "invalid_argument", 400},  // not a map
      {"RegisterPair", register_json("x", a.map, R"(,"preset":"sofa")"), "invalid_argument", 400},
      {"RegisterPair", register_json("x", a.map, R"(,"follow":2)"), "invalid_argument", 400},
      {"RegisterPair", R"({"pair_id":"x"})", "invalid_argument", 400},
      {"RegisterPair", R"({"pair_id":"x","map_path":")" + a.map + R"(","target_object":"nope"})",
       "not_found", 404},
      {"RegisterPair", R"({"pair_id": 5, )", "malformed", 400},
      {"RegisterPair", R"({"no_such_field": 1})", "malformed", 400},
      {"GetPair", R"({"pair_id":"nope"})", "not_found", 404},
      {"RemovePair", R"({"pair_id":"chairs"})", "failed_precondition", 412},
      {"RemovePair", R"({"pair_id":"nope"})", "not_found", 404},
      {"GetJob", R"({"job_id":"job-99"})", "not_found", 404},
      {"ReloadConfig", "[]", "malformed", 400},
      {"DropTables", "{}", "bad_route", 404},
  };
  for (const Case& c : cases) {
    r = call(**d, c.method, c.body);
    EXPECT_EQ(r.status, c.status) << c.method << " " << c.body << " -> " << r.body;
    EXPECT_EQ(twirp_code(r), c.code) << c.method << " " << c.body << " -> " << r.body;
  }
  r = http_call((*d)->endpoint("http"), "POST", "/twirp/hoi.v1.Admin/ListPairs",
                {"Content-Type: text/plain", "Authorization: Bearer " + admin_token(**d)}, "{}");
  EXPECT_EQ(twirp_code(r), "malformed");
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "reg1"}));  // nothing changed

  // A rig on the registered pair is served.
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "bob", nullptr, "reg1");
  ASSERT_TRUE(sub && rig_conn);
  stream_frames(rig_conn.get(), 5, 100);
  Envelope e;
  ASSERT_TRUE(receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); }));
  EXPECT_EQ(e.pose().pair_id(), "reg1");
  const auto sessions = parse<hoi::v1::ListSessionsResponse>(call(**d, "ListSessions"));
  ASSERT_EQ(sessions.performers_size(), 1);
  EXPECT_EQ(sessions.performers(0).performer(), "bob");
  EXPECT_EQ(sessions.performers(0).pair_id(), "reg1");
  EXPECT_GE(sessions.subscribers(), 1u);

  r = call(**d, "RemovePair", R"({"pair_id":"reg1"})");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));
  // Its stored map goes with it (no other pair names it).
  EXPECT_FALSE(fs::exists((*d)->dir() + "/store/maps/" + reg.pair().map_sha256() + ".hoimap"));
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Admin, RestartRestoresRegisteredPairsAndNothingElse) {
  const TestAssets& a = test_assets();
  std::string sha_kept;
  {
    auto d = Daemon::start("admin_restart", pair_yaml(true));
    ASSERT_TRUE(d.ok()) << d.status().to_string();
    ASSERT_EQ(call(**d, "RegisterPair", register_json("kept", a.identity_map)).status, 200);
    ASSERT_EQ(call(**d, "RegisterPair", register_json("gone", a.map)).status, 200);
    ASSERT_EQ(call(**d, "RemovePair", R"({"pair_id":"gone"})").status, 200);
    sha_kept = parse<hoi::v1::Pair>(call(**d, "GetPair", R"({"pair_id":"kept"})")).map_sha256();
    (*d)->kill_hard();  // no orderly shutdown: the store must already be complete
  }
  auto d = Daemon::start("admin_restart", pair_yaml(true), 30, /*fresh=*/false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "kept"}));
  const auto kept = parse<hoi::v1::Pair>(call(**d, "GetPair", R"({"pair_id":"kept"})"));
  EXPECT_EQ(kept.origin(), "registry");
  EXPECT_EQ(kept.map_sha256(), sha_kept);
  std::size_t maps = 0;
  for (const auto& f : fs::directory_iterator((*d)->dir() + "/store/maps"))
    maps += f.path().extension() == ".hoimap";
  EXPECT_EQ(maps, 1u);
  (*d)->kill_hard();
  // An orphan map and a stale temp file (a kill between the map's and the registry's write).
  fs::copy_file(a.map, (*d)->dir() + "/store/maps/" + std::string(64, 'a') + ".hoimap");
  std::ofstream((*d)->dir() + "/store/registry.json.tmp") << "{\"version\": 1, \"entries\": [";
  d = Daemon::start("admin_restart", pair_yaml(true), 30, false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "kept"}));
  EXPECT_FALSE(fs::exists((*d)->dir() + "/store/maps/" + std::string(64, 'a') + ".hoimap"));
  EXPECT_FALSE(fs::exists((*d)->dir() + "/store/registry.json.tmp"));
}

TEST(Admin, CorruptStoreEntriesAreRefusedAndTheRestServes) {
  const TestAssets& a = test_assets();
  std::string bad_sha, dir;
  {
    auto d = Daemon::start("admin_corrupt", pair_yaml(true));
    ASSERT_TRUE(d.ok()) << d.status().to_string();
    dir = (*d)->dir();
    ASSERT_EQ(call(**d, "RegisterPair", register_json("good", a.identity_map)).status, 200);
    const auto r = call(**d, "RegisterPair", register_json("bad", a.map));
    ASSERT_EQ(r.status, 200);
    bad_sha = parse<hoi::v1::RegisterPairResponse>(r).pair().map_sha256();
    EXPECT_EQ((*d)->stop(), 0);
  }
  // Truncate the stored map of "bad".
  {
    const std::string path = dir + "/store/maps/" + bad_sha + ".hoimap";
    const std::string bytes = read_file(path);
    ASSERT_GT(bytes.size(), 100u);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  }
  auto d = Daemon::start("admin_corrupt", pair_yaml(true), 30, false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "good"}));
  HttpResponse r = call(**d, "GetPair", R"({"pair_id":"bad"})");
  EXPECT_EQ(twirp_code(r), "data_loss") << r.body;
  EXPECT_NE(r.body.find("could not be loaded"), std::string::npos) << r.body;
  EXPECT_NE((*d)->log().find("registered pair 'bad' not restored"), std::string::npos);
  EXPECT_GE((*d)->metric("hoi_map_load_failures_total"), 1);
  // Serving goes on, and the broken entry can be removed.
  auto rig_conn = rig(**d, "carol", nullptr, "good");
  ASSERT_TRUE(rig_conn);
  EXPECT_EQ(call(**d, "RemovePair", R"({"pair_id":"bad"})").status, 200);
  EXPECT_EQ(twirp_code(call(**d, "GetPair", R"({"pair_id":"bad"})")), "not_found");
  EXPECT_EQ((*d)->stop(), 0);

  // A corrupt registry: config pairs serve, registry writes are refused, the file is kept.
  std::ofstream((*d)->dir() + "/store/registry.json", std::ios::trunc) << "{\"version\": 1, \"entr";
  d = Daemon::start("admin_corrupt", pair_yaml(true), 30, false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));
  r = call(**d, "RegisterPair", register_json("new", a.identity_map));
  EXPECT_EQ(twirp_code(r), "failed_precondition") << r.body;
  EXPECT_EQ(read_file((*d)->dir() + "/store/registry.json"), "{\"version\": 1, \"entr");
  EXPECT_NE((*d)->log().find("registry.json is corrupt"), std::string::npos);
}

TEST(Admin, JobBuildsAPairFromASpecAndServesIt) {
  auto d = Daemon::start("admin_job", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string spec = write_template_spec((*d)->dir() + "/spec");
  HttpResponse r =
      call(**d, "RegisterPair",
           R"({"pair_id":"built","spec_path":")" + spec + R"(","target_object":"local_chair"})");
  ASSERT_EQ(r.status, 200) << r.body;
  const std::string job_id = parse<hoi::v1::RegisterPairResponse>(r).job_id();
  ASSERT_FALSE(job_id.empty());
  // A second job for the same pair while the first runs: refused.
  r = call(**d, "RegisterPair", R"({"pair_id":"built","spec_path":")" + spec + "\"}");
  EXPECT_EQ(twirp_code(r), "already_exists") << r.body;
  // Progress is visible while it runs.
  std::set<std::string> stages;
  hoi::v1::Job job;
  wait_until(
      [&] {
        job = get_job(**d, job_id);
        if (!job.stage().empty()) stages.insert(job.stage());
        EXPECT_GE(job.fraction(), 0.0);
        EXPECT_LE(job.fraction(), 1.0);
        return finished(job);
      },
      120);
  ASSERT_EQ(job.state(), hoi::v1::Job::SUCCEEDED) << job.DebugString();
  EXPECT_EQ(job.exit_code(), 0);
  EXPECT_EQ(job.stage(), "done");
  EXPECT_GE(stages.size(), 2u);
  EXPECT_GT(job.finished_unix_ms(), job.started_unix_ms() - 1);
  EXPECT_EQ(job.pair().pair_id(), "built");
  EXPECT_NE(job.report_json().find("\"fold_free\": true"), std::string::npos) << job.report_json();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "built"}));
  EXPECT_EQ((*d)->metric("hoi_jobs{state=\"succeeded\"}"), 1);
  // The job's directory is cleaned up; the pair survives a restart.
  EXPECT_TRUE(fs::is_empty((*d)->dir() + "/store/jobs"));
  EXPECT_EQ(parse<hoi::v1::ListJobsResponse>(call(**d, "ListJobs")).jobs_size(), 1);
  auto rig_conn = rig(**d, "dave", nullptr, "built");
  ASSERT_TRUE(rig_conn);
  rig_conn.reset();
  EXPECT_EQ((*d)->stop(), 0);
  d = Daemon::start("admin_job", pair_yaml(true), 30, false);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "built"}));

  // Inline spec text with a missing mesh: the tool's own message comes back.
  r = call(
      **d, "RegisterPair",
      R"({"pair_id":"broken","spec_yaml":"version: 1\nsource: {mesh: /nope/a.obj}\ntarget: {mesh: /nope/b.obj}\n"})");
  ASSERT_EQ(r.status, 200) << r.body;
  job = wait_job(**d, parse<hoi::v1::RegisterPairResponse>(r).job_id());
  EXPECT_EQ(job.state(), hoi::v1::Job::FAILED);
  EXPECT_NE(job.exit_code(), 0);
  EXPECT_NE(job.error().find("/nope/a.obj"), std::string::npos) << job.DebugString();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "built"}));
}

// The fidelity gate through the daemon: a spec whose bound the map cannot meet fails its job
// with the gate's message and exit code 4, and nothing is served; allow_unfaithful serves it.
TEST(Admin, UnfaithfulMapFailsItsJobUnlessAllowed) {
  auto d = Daemon::start("admin_unfaithful", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  std::string spec = write_template_spec((*d)->dir() + "/spec");
  {
    std::ifstream in(spec);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "max_contact_p95_m: 0.04", to = "max_contact_p95_m: 0.001";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), to);
    std::ofstream(spec) << text;
  }
  HttpResponse r = call(**d, "RegisterPair", R"({"pair_id":"strict","spec_path":")" + spec + "\"}");
  ASSERT_EQ(r.status, 200) << r.body;
  hoi::v1::Job job = wait_job(**d, parse<hoi::v1::RegisterPairResponse>(r).job_id());
  EXPECT_EQ(job.state(), hoi::v1::Job::FAILED) << job.DebugString();
  EXPECT_EQ(job.exit_code(), 4);
  EXPECT_NE(job.error().find("(p95) from the raw"), std::string::npos) << job.DebugString();
  EXPECT_NE(job.error().find("seat"), std::string::npos) << job.DebugString();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));
  r = call(**d, "RegisterPair",
           R"({"pair_id":"strict","spec_path":")" + spec + R"(","allow_unfaithful":true})");
  ASSERT_EQ(r.status, 200) << r.body;
  job = wait_job(**d, parse<hoi::v1::RegisterPairResponse>(r).job_id());
  EXPECT_EQ(job.state(), hoi::v1::Job::SUCCEEDED) << job.DebugString();
  EXPECT_NE(job.report_json().find("\"faithful\": false"), std::string::npos) << job.report_json();
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "strict"}));
}

// A stand-in for hoi-preprocess whose behaviour the test picks by the spec's first line:
// hang, crash, or print progress and then fail like the real tool. It writes its pid to
// DIR/MODE.pid (a hanging one keeps that pid: it execs), so the test follows the very
// process it caused, and says by its stage when it ignores SIGTERM.
std::string write_fake_tool(const std::string& dir) {
  std::string path = dir + "/fake-preprocess.sh";
  std::ofstream(path) << R"(#!/bin/sh
spec=""
while [ $# -gt 0 ]; do [ "$1" = --spec ] && spec="$2"; shift; done
mode=$(head -n1 "$spec")
echo $$ > ")" + dir + R"(/$mode.pid"
echo '{"stage":"import","fraction":0.5,"message":"reading"}'
echo "fake tool: mode $mode" >&2
case "$mode" in
  hang) exec sleep 1000 ;;
  crash) kill -SEGV $$ ;;
  ignore-term) trap '' TERM; echo '{"stage":"ignoring-term","fraction":0.5}'; while :; do sleep 1; done ;;
esac
exit 1
)";
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

TEST(Admin, JobsThatHangCrashOrAreCancelledCannotHurtTheDaemon) {
  const std::string tools = (fs::path(test_assets().dir) / "fake_tools").string();
  fs::create_directories(tools);
  const std::string fake = write_fake_tool(tools);
  auto d = Daemon::start("admin_jobfail",
                         pair_yaml(true) + "jobs: {preprocess: " + fake + ", time_limit_s: 2}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto submit = [&](const std::string& id, const std::string& mode) {
    const HttpResponse r =
        call(**d, "RegisterPair", R"({"pair_id":")" + id + R"(","spec_yaml":")" + mode + "\\n\"}");
    EXPECT_EQ(r.status, 200) << r.body;
    return parse<hoi::v1::RegisterPairResponse>(r).job_id();
  };
  // The rig keeps being served throughout.
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "erin");
  ASSERT_TRUE(sub && rig_conn);

  const auto t0 = Clock::now();
  hoi::v1::Job hang = wait_job(**d, submit("p_hang", "hang"), 30);
  EXPECT_EQ(hang.state(), hoi::v1::Job::FAILED);
  EXPECT_NE(hang.error().find("time limit of 2 s"), std::string::npos) << hang.DebugString();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(15));
  ASSERT_GE(hang.log_tail_size(), 1);
  EXPECT_EQ(hang.log_tail(0), "fake tool: mode hang");
  EXPECT_EQ(hang.stage(), "import");

  hoi::v1::Job crash = wait_job(**d, submit("p_crash", "crash"), 30);
  EXPECT_EQ(crash.state(), hoi::v1::Job::FAILED);
  EXPECT_EQ(crash.exit_code(), -SIGSEGV);
  EXPECT_NE(crash.error().find("signal 11"), std::string::npos) << crash.DebugString();

  hoi::v1::Job plain = wait_job(**d, submit("p_fail", "fail"), 30);
  EXPECT_EQ(plain.exit_code(), 1);
  EXPECT_NE(plain.error().find("fake tool: mode fail"), std::string::npos) << plain.DebugString();

  // Cancel one that ignores SIGTERM (SIGKILL follows), and one still queued behind it.
  const std::string stubborn = submit("p_stubborn", "ignore-term");
  const std::string queued = submit("p_queued", "hang");
  EXPECT_EQ(parse<hoi::v1::Job>(call(**d, "GetJob", R"({"job_id":")" + queued + "\"}")).state(),
            hoi::v1::Job::QUEUED);
  EXPECT_EQ(call(**d, "CancelJob", R"({"job_id":")" + queued + "\"}").status, 200);
  // Cancelled only once it ignores SIGTERM, so the SIGKILL that follows is what ends it.
  EXPECT_TRUE(wait_until([&] { return get_job(**d, stubborn).stage() == "ignoring-term"; }, 20));
  EXPECT_EQ(call(**d, "CancelJob", R"({"job_id":")" + stubborn + "\"}").status, 200);
  EXPECT_EQ(wait_job(**d, stubborn, 20).state(), hoi::v1::Job::CANCELLED);
  EXPECT_EQ(wait_job(**d, queued, 5).state(), hoi::v1::Job::CANCELLED);
  EXPECT_EQ((*d)->metric("hoi_jobs{state=\"failed\"}"), 3);
  EXPECT_EQ((*d)->metric("hoi_jobs{state=\"cancelled\"}"), 2);
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));

  stream_frames(rig_conn.get(), 5, 100);
  Envelope e;
  EXPECT_TRUE(receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); }));
  EXPECT_TRUE((*d)->alive());

  // A daemon killed while its job runs takes the child with it.
  // Only the child this job started is watched (its pid, from its pid file), through a pidfd
  // opened while it runs, so no other process on the machine can be mistaken for it.
  fs::remove(tools + "/hang.pid");
  const std::string running = submit("p_orphan", "hang");
  ASSERT_TRUE(wait_until([&] { return get_job(**d, running).stage() == "import"; }, 10));
  const pid_t orphan = static_cast<pid_t>(std::stol(read_file(tools + "/hang.pid")));
  const int orphan_fd = static_cast<int>(::syscall(SYS_pidfd_open, orphan, 0));
  ASSERT_GE(orphan_fd, 0) << "the job's child " << orphan << " is not running";
  (*d)->kill_hard();
  pollfd gone{orphan_fd, POLLIN, 0};
  EXPECT_EQ(::poll(&gone, 1, 10000), 1) << "the job's child " << orphan << " outlived the daemon";
  ::close(orphan_fd);
  d = Daemon::start("admin_jobfail",
                    pair_yaml(true) + "jobs: {preprocess: " + fake + ", time_limit_s: 2}\n", 30,
                    false);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));
  EXPECT_EQ(twirp_code(call(**d, "GetJob", R"({"job_id":")" + running + "\"}")), "not_found");
}

TEST(Admin, ReplacedMapReachesPerformersAtAFrameBoundaryWithoutLoss) {
  auto d = Daemon::start("admin_swap", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const TestAssets& a = test_assets();
  ASSERT_EQ(call(**d, "RegisterPair", register_json("live", a.map, R"(,"latest_frame_wins":false)"))
                .status,
            200);
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "frank", nullptr, "live");
  ASSERT_TRUE(sub && rig_conn);
  constexpr std::size_t kFrames = 300;
  std::thread sender([&] { stream_frames(rig_conn.get(), kFrames, 200); });
  // Swap twice while frames flow: after a quarter and after half of them were solved.
  EXPECT_TRUE((*d)->wait_metric("hoi_frames_solved_total", static_cast<double>(kFrames) / 4));
  HttpResponse r =
      call(**d, "RegisterPair",
           register_json("live", a.identity_map, R"(,"latest_frame_wins":false,"replace":true)"));
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE((*d)->wait_metric("hoi_frames_solved_total", static_cast<double>(kFrames) / 2));
  r = call(**d, "RegisterPair",
           register_json("live", a.map, R"(,"latest_frame_wins":false,"replace":true)"));
  EXPECT_EQ(r.status, 200) << r.body;
  sender.join();
  std::vector<std::uint64_t> seqs;
  Envelope e;
  while (seqs.size() < kFrames &&
         receive_until(
             sub.get(), &e, [](const Envelope& m) { return m.has_pose(); }, 10)) {
    seqs.push_back(e.pose().source_sequence());
    EXPECT_TRUE(e.pose().solved());
  }
  ASSERT_EQ(seqs.size(), kFrames);
  for (std::size_t i = 0; i < kFrames; ++i) EXPECT_EQ(seqs[i], i + 1);
  EXPECT_EQ((*d)->metric("hoi_drops_total{reason=\"frame_queue\"}"), 0);
  const auto p = parse<hoi::v1::Pair>(call(**d, "GetPair", R"({"pair_id":"live"})"));
  EXPECT_EQ(p.performers(), 1u);
  EXPECT_NE((*d)->log().find("registered or replaced"), std::string::npos);
}

TEST(Admin, ReloadConfigAppliesPairsAndReportsWhatNeedsARestart) {
  const TestAssets& a = test_assets();
  auto d = Daemon::start("admin_reload", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string path = (*d)->dir() + "/room.yaml";
  const std::string original = read_file(path);
  // A broken file changes nothing.
  std::ofstream(path, std::ios::trunc) << original << "pairs: [oops\n";
  HttpResponse r = call(**d, "ReloadConfig");
  EXPECT_EQ(twirp_code(r), "invalid_argument") << r.body;
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs"}));
  // Pair "chairs" goes, "second" comes, and a limit change waits for a restart.
  std::string next = original;
  next.replace(next.find("  - id: chairs"), 14, "  - id: second");
  next.replace(next.find("idle_timeout_s: 30"), 18, "idle_timeout_s: 20");
  std::ofstream(path, std::ios::trunc) << next;
  r = call(**d, "ReloadConfig");
  ASSERT_EQ(r.status, 200) << r.body;
  auto res = parse<hoi::v1::ReloadConfigResponse>(r);
  EXPECT_EQ(std::vector<std::string>(res.added().begin(), res.added().end()),
            std::vector<std::string>{"second"});
  EXPECT_EQ(std::vector<std::string>(res.removed().begin(), res.removed().end()),
            std::vector<std::string>{"chairs"});
  EXPECT_EQ(std::vector<std::string>(res.restart_required().begin(), res.restart_required().end()),
            std::vector<std::string>{"limits"});
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"second"}));
  // The map of "second" changes: replaced.
  fs::copy_file(a.identity_map, (*d)->dir() + "/swapped.hoimap");
  next.replace(next.find(a.map), a.map.size(), (*d)->dir() + "/swapped.hoimap");
  std::ofstream(path, std::ios::trunc) << next;
  res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  EXPECT_EQ(std::vector<std::string>(res.replaced().begin(), res.replaced().end()),
            std::vector<std::string>{"second"});
  res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));  // nothing new
  EXPECT_EQ(res.added_size() + res.removed_size() + res.replaced_size() + res.errors_size(), 0);
}

TEST(Admin, RegisteredPairsFollowTheirObjectWhenTheConfigMovesIt) {
  const TestAssets& a = test_assets();
  auto d = Daemon::start("admin_replace", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  ASSERT_EQ(call(**d, "RegisterPair", register_json("reg1", a.identity_map)).status, 200);
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "bob", nullptr, "reg1");
  ASSERT_TRUE(sub && rig_conn);
  // The root of the pose for frame `seq` (the same captured frame each time).
  auto root_after = [&](std::uint64_t seq) {
    EXPECT_TRUE(send_frame(rig_conn.get(), 0, seq).ok());
    Envelope e;
    Eigen::Vector3d root = Eigen::Vector3d::Constant(std::nan(""));
    while (receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); })) {
      if (e.pose().source_sequence() != seq) continue;
      root = Eigen::Vector3d(e.pose().joint_positions_m(0), e.pose().joint_positions_m(1),
                             e.pose().joint_positions_m(2));
      break;
    }
    return root;
  };
  const Eigen::Vector3d before = root_after(1);
  ASSERT_TRUE(before.allFinite());
  // The viewer's /v1/room says where the chair stands: the config in force, before and after.
  const auto chair_position = [&] {
    const HttpResponse r = http_call((*d)->endpoint("http"), "GET", "/v1/room", {}, "");
    const auto view = parse<hoi::v1::RoomView>(r);
    EXPECT_EQ(view.objects_size(), 1) << r.body;
    const auto& p = view.objects(0).room_from_object().position();
    return std::vector<double>(p.begin(), p.end());
  };
  EXPECT_EQ(chair_position(), (std::vector<double>{0, 0, 0}));
  // The config moves the chair 1 m along x: the registered pair is replaced at the new place.
  const std::string path = (*d)->dir() + "/room.yaml";
  std::string moved = read_file(path);
  const std::string mesh_line = "    mesh: " + a.local_chair + "\n";
  ASSERT_NE(moved.find(mesh_line), std::string::npos);
  moved.replace(moved.find(mesh_line), mesh_line.size(),
                mesh_line + "    room_from_object: {position: [1.0, 0, 0]}\n");
  std::ofstream(path, std::ios::trunc) << moved;
  auto res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  EXPECT_EQ(res.errors_size(), 0) << res.DebugString();
  const std::set<std::string> replaced(res.replaced().begin(), res.replaced().end());
  EXPECT_EQ(replaced, (std::set<std::string>{"chairs", "reg1"}));
  EXPECT_TRUE(res.restart_required().empty()) << res.DebugString();
  EXPECT_EQ(chair_position(), (std::vector<double>{1, 0, 0}));
  // The performer follows (a frame boundary later); the avatar moved with the chair.
  Eigen::Vector3d after = root_after(2);
  for (std::uint64_t s = 3; s < 20 && !(std::abs(after.x() - before.x() - 1.0) < 1e-3); ++s)
    after = root_after(s);
  EXPECT_NEAR(after.x() - before.x(), 1.0, 1e-3);
  EXPECT_NEAR(after.y(), before.y(), 1e-3);
  EXPECT_NEAR(after.z(), before.z(), 1e-3);
  // Nothing changed since: nothing is replaced.
  res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  EXPECT_EQ(res.added_size() + res.removed_size() + res.replaced_size() + res.errors_size(), 0)
      << res.DebugString();
  // The object goes from the config: the registered pair keeps its place, and says so.
  std::string gone = moved;
  gone.replace(gone.find("  - id: local_chair"), 19, "  - id: other_chair");
  gone.replace(gone.find("target_object: local_chair"), 26, "target_object: other_chair");
  std::ofstream(path, std::ios::trunc) << gone;
  res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  ASSERT_EQ(res.errors_size(), 1) << res.DebugString();
  EXPECT_NE(res.errors(0).find("registered pair 'reg1' stands at object 'local_chair'"),
            std::string::npos)
      << res.errors(0);
  EXPECT_TRUE(pair_ids(**d).count("reg1"));
  EXPECT_EQ((*d)->stop(), 0);
}

// The AR viewer's placement: SetObjectPlacement moves the object and every pair at it (the
// avatar moves with the chair, at a frame boundary), is stored, wins over room.yaml on reload
// and across a restart, and ClearObjectPlacement hands the object back to the file.
TEST(Admin, SetObjectPlacementMovesTheObjectAndItsAvatarsAndIsStored) {
  auto d = Daemon::start("admin_placement", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "bob");
  ASSERT_TRUE(sub && rig_conn);
  auto root_after = [&](std::uint64_t seq) {
    EXPECT_TRUE(send_frame(rig_conn.get(), 0, seq).ok());
    Envelope e;
    Eigen::Vector3d root = Eigen::Vector3d::Constant(std::nan(""));
    while (receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); })) {
      if (e.pose().source_sequence() != seq) continue;
      root = Eigen::Vector3d(e.pose().joint_positions_m(0), e.pose().joint_positions_m(1),
                             e.pose().joint_positions_m(2));
      break;
    }
    return root;
  };
  const Eigen::Vector3d before = root_after(1);
  ASSERT_TRUE(before.allFinite());
  const auto room_object = [](const Daemon& dd) {
    const HttpResponse r = http_call(dd.endpoint("http"), "GET", "/v1/room", {}, "");
    const auto view = parse<hoi::v1::RoomView>(r);
    EXPECT_EQ(view.objects_size(), 1) << r.body;
    return view.objects_size() == 1 ? view.objects(0) : hoi::v1::RoomObject();
  };
  const auto position = [](const hoi::v1::RoomObject& o) {
    const auto& p = o.room_from_object().position();
    return std::vector<double>(p.begin(), p.end());
  };
  EXPECT_EQ(room_object(**d).placement_origin(), "config");

  // Bad input: the error names what is wrong, nothing moves, nothing is stored.
  const auto expect_error = [&](const std::string& json, const std::string& code,
                                const std::string& names) {
    const HttpResponse r = call(**d, "SetObjectPlacement", json);
    EXPECT_EQ(twirp_code(r), code) << json << " → " << r.body;
    EXPECT_NE(parse<hoi::v1::TwirpError>(r).msg().find(names), std::string::npos)
        << json << " → " << r.body;
  };
  expect_error(R"({"placement":{"object_id":"no_such_chair","x":1}})", "not_found",
               "no_such_chair");
  expect_error(R"({"placement":{"object_id":"local_chair","x":"NaN"}})", "invalid_argument",
               "placement.x");
  expect_error(R"({"placement":{"object_id":"local_chair","z":"-Infinity"}})", "invalid_argument",
               "placement.z");
  expect_error(R"({"placement":{"object_id":"local_chair","x":250}})", "invalid_argument",
               "placement.x");
  expect_error(R"({"placement":{"object_id":"local_chair","y":1.5}})", "invalid_argument",
               "placement.y");
  expect_error(R"({"placement":{"object_id":"local_chair","yaw_deg":720}})", "invalid_argument",
               "placement.yaw_deg");
  expect_error(R"({"placement":{"object_id":"../etc","x":1}})", "invalid_argument",
               "placement.object_id");
  expect_error(R"({})", "invalid_argument", "placement");
  EXPECT_EQ(twirp_code(call(**d, "SetObjectPlacement", R"({"placement":{"x":[1]}})")), "malformed");
  EXPECT_EQ(twirp_code(call(**d, "ClearObjectPlacement", R"({"object_id":"local_chair"})")),
            "not_found");
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{0, 0, 0}));
  const std::string stored_file = (*d)->dir() + "/store/placements.json";
  EXPECT_FALSE(fs::exists(stored_file));

  // The placement: 1 m along x, 0.5 m along z, turned 90° (its front, +Z, now faces +X).
  HttpResponse r = call(**d, "SetObjectPlacement",
                        R"({"placement":{"object_id":"local_chair","x":1,"y":0,"z":0.5,)"
                        R"("yaw_deg":90}})");
  ASSERT_EQ(r.status, 200) << r.body;
  auto placed = parse<hoi::v1::ObjectPlacementResponse>(r);
  EXPECT_EQ(placed.origin(), "store");
  EXPECT_EQ(std::vector<std::string>(placed.replaced().begin(), placed.replaced().end()),
            std::vector<std::string>{"chairs"});
  EXPECT_EQ(placed.errors_size(), 0) << placed.DebugString();
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{1, 0, 0.5}));
  EXPECT_EQ(room_object(**d).room_from_object().yaw_deg(), 90);
  EXPECT_EQ(room_object(**d).placement_origin(), "store");
  {
    hoi::v1::PlacementFile file;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(stored_file), &file).ok())
        << read_file(stored_file);
    ASSERT_EQ(file.placements_size(), 1);
    EXPECT_EQ(file.placements(0).object_id(), "local_chair");
    EXPECT_EQ(file.placements(0).x(), 1);
    EXPECT_EQ(file.placements(0).z(), 0.5);
    EXPECT_EQ(file.placements(0).yaw_deg(), 90);
  }
  // The avatar moved with the chair: the same captured frame, turned 90° about +Y at the old
  // origin and carried to the new one (R_y(90°) takes (x, y, z) to (z, y, -x)).
  const Eigen::Vector3d expected(before.z() + 1.0, before.y(), -before.x() + 0.5);
  Eigen::Vector3d after = root_after(2);
  for (std::uint64_t s = 3; s < 20 && !((after - expected).norm() < 1e-3); ++s)
    after = root_after(s);
  EXPECT_LT((after - expected).norm(), 1e-3) << after.transpose() << " vs " << expected.transpose();

  // ReloadConfig keeps the stored placement over the file's and says so.
  auto res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  EXPECT_EQ(
      std::vector<std::string>(res.stored_placements().begin(), res.stored_placements().end()),
      std::vector<std::string>{"local_chair"});
  EXPECT_EQ(res.replaced_size() + res.errors_size(), 0) << res.DebugString();
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{1, 0, 0.5}));

  // A restart comes back with it (before any rig connects).
  rig_conn.reset();
  sub.reset();
  ASSERT_EQ((*d)->stop(), 0);
  d = Daemon::start("admin_placement", pair_yaml(true), 30, /*fresh=*/false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{1, 0, 0.5}));
  EXPECT_EQ(room_object(**d).placement_origin(), "store");
  EXPECT_NE((*d)->log().find("object 'local_chair' at its stored placement"), std::string::npos);
  sub = subscriber((*d)->endpoint("subscribe_tcp"));
  rig_conn = rig(**d, "bob");
  ASSERT_TRUE(sub && rig_conn);
  EXPECT_LT((root_after(1) - expected).norm(), 1e-3);

  // Cleared: back to room.yaml's placement, and the avatar with it.
  r = call(**d, "ClearObjectPlacement", R"({"object_id":"local_chair"})");
  ASSERT_EQ(r.status, 200) << r.body;
  placed = parse<hoi::v1::ObjectPlacementResponse>(r);
  EXPECT_EQ(placed.origin(), "config");
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(room_object(**d).placement_origin(), "config");
  after = root_after(2);
  for (std::uint64_t s = 3; s < 20 && !((after - before).norm() < 1e-3); ++s) after = root_after(s);
  EXPECT_LT((after - before).norm(), 1e-3);
  EXPECT_EQ(read_file(stored_file).find("local_chair"), std::string::npos);

  // A stored placement whose object leaves room.yaml: reported on reload, and still clearable.
  ASSERT_EQ(
      call(**d, "SetObjectPlacement", R"({"placement":{"object_id":"local_chair","x":1}})").status,
      200);
  const std::string path = (*d)->dir() + "/room.yaml";
  std::string gone = read_file(path);
  gone.replace(gone.find("  - id: local_chair"), 19, "  - id: other_chair");
  gone.replace(gone.find("target_object: local_chair"), 26, "target_object: other_chair");
  std::ofstream(path, std::ios::trunc) << gone;
  res = parse<hoi::v1::ReloadConfigResponse>(call(**d, "ReloadConfig"));
  ASSERT_EQ(res.errors_size(), 1) << res.DebugString();
  EXPECT_NE(res.errors(0).find("object 'local_chair' has a stored placement"), std::string::npos)
      << res.errors(0);
  r = call(**d, "ClearObjectPlacement", R"({"object_id":"local_chair"})");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(read_file(stored_file).find("local_chair"), std::string::npos);
  EXPECT_EQ(twirp_code(call(**d, "ClearObjectPlacement", R"({"object_id":"local_chair"})")),
            "not_found");

  // A corrupt placements.json: kept as it is, room.yaml's placement serves, writes refused.
  ASSERT_EQ((*d)->stop(), 0);
  std::ofstream(stored_file, std::ios::trunc) << R"({"version": 1, "placements": [{"object_id": )";
  d = Daemon::start("admin_placement", pair_yaml(true), 30, /*fresh=*/false);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_NE((*d)->log().find("placements.json is corrupt"), std::string::npos) << (*d)->log();
  EXPECT_EQ(room_object(**d).placement_origin(), "config");
  r = call(**d, "SetObjectPlacement", R"({"placement":{"object_id":"local_chair","x":1}})");
  EXPECT_EQ(twirp_code(r), "failed_precondition") << r.body;
  EXPECT_EQ(read_file(stored_file), R"({"version": 1, "placements": [{"object_id": )");
  EXPECT_EQ(position(room_object(**d)), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ((*d)->stop(), 0);
}

TEST(Access, RoomTokensGuardEveryStreamEndpoint) {
  const std::string dir = (fs::path(test_assets().dir) / "tokens").string();
  fs::create_directories(dir);
  const std::string rig_token = "rig-token-0123456789abcdef",
                    sub_token = "sub-token-0123456789abcdef";
  std::ofstream(dir + "/rig.token") << rig_token << "\n";
  std::ofstream(dir + "/sub.token") << sub_token << "\n";
  auto d =
      Daemon::start("access", pair_yaml(true) + "auth: {rig_token_file: " + dir +
                                  "/rig.token, subscriber_token_file: " + dir + "/sub.token}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  // Wrong or missing tokens, on TCP and WebSocket, for both roles: a fatal UNAUTHENTICATED.
  for (const std::string& address : std::vector<std::string>{
           (*d)->endpoint("ingest_tcp"), "ws://" + (*d)->endpoint("http") + "/v1/stream"}) {
    for (const std::string& token :
         std::vector<std::string>{std::string(), sub_token, rig_token + "x"}) {
      auto c = connect_or_die(address);
      ASSERT_TRUE(c);
      hoi::v1::Hello h;
      h.set_role(hoi::v1::ROLE_RIG);
      h.set_performer("mallory");
      h.set_auth_token(token);
      *h.mutable_skeleton() = sit_motion().skeleton;
      auto w = c->hello(h);
      ASSERT_FALSE(w.ok()) << address;
      EXPECT_NE(w.status().message().find("UNAUTHENTICATED"), std::string::npos)
          << w.status().to_string();
    }
  }
  for (const std::string& address : std::vector<std::string>{
           (*d)->endpoint("subscribe_tcp"), "ws://" + (*d)->endpoint("http") + "/v1/stream"}) {
    auto c = connect_or_die(address);
    hoi::v1::Hello h;
    h.set_role(hoi::v1::ROLE_SUBSCRIBER);
    h.set_auth_token(rig_token);  // the other role's token grants nothing here
    auto w = c->hello(h);
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.status().message().find("UNAUTHENTICATED"), std::string::npos)
        << w.status().to_string();
  }
  EXPECT_GE((*d)->metric("hoi_auth_failures_total"), 8);
  EXPECT_EQ((*d)->metric("hoi_performers"), 0);
  // The right tokens: served, over TCP and over UDP with the Welcome's session token.
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"), {}, sub_token);
  hoi::v1::Welcome welcome;
  auto rig_conn = rig(**d, "alice", &welcome, "", rig_token);
  ASSERT_TRUE(sub && rig_conn);
  stream_frames(rig_conn.get(), 3, 100);
  Envelope e;
  EXPECT_TRUE(receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); }));
  // hoi-rig with a wrong token fails and says why.
  const std::string log = dir + "/rig.log";
  EXPECT_NE(
      run_process({HOI_RIG_BIN, "--server", (*d)->endpoint("ingest_tcp"), "--motion",
                   test_assets().sit_bvh, "--performer", "x", "--token", "wrong-token-0123456789"},
                  30, log),
      0);
  EXPECT_NE(read_file(log).find("UNAUTHENTICATED"), std::string::npos) << read_file(log);
  EXPECT_EQ((*d)->log().find(rig_token), std::string::npos);
  EXPECT_EQ((*d)->log().find(sub_token), std::string::npos);
}

TEST(Access, PerAddressConnectionAndFrameRateLimitsHold) {
  auto d =
      Daemon::start("limits_addr",
                    pair_yaml(true, "  max_connections_per_address: 2\n  max_frame_rate_hz: 50\n"));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto a = connect_or_die((*d)->endpoint("subscribe_tcp"));
  auto b = connect_or_die((*d)->endpoint("subscribe_tcp"));
  auto c = connect_or_die((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(a && b && c);
  auto err = expect_error(c.get());
  ASSERT_TRUE(err.ok()) << err.status().to_string();
  EXPECT_EQ(err->code(), Error::RESOURCE_EXHAUSTED);
  EXPECT_EQ((*d)->metric("hoi_refused_per_address_total"), 1);
  // Another listener has its own count.
  auto rig_conn = rig(**d, "fast");
  ASSERT_TRUE(rig_conn);
  // 400 frames at ~400 Hz against a 50 Hz limit (1 s burst): most are dropped and counted.
  stream_frames(rig_conn.get(), 400, 400);
  ASSERT_TRUE((*d)->wait_metric("hoi_drops_total{reason=\"rate_limit\"}", 200));
  EXPECT_LE((*d)->metric("hoi_frames_in_total"), 150);
  // A connection slot frees when its connection ends (the daemon counts the close once the
  // slot is released).
  const double closed = (*d)->metric("hoi_connections_closed_total");
  a.reset();
  ASSERT_TRUE((*d)->wait_metric("hoi_connections_closed_total", closed + 1));
  auto again = subscriber((*d)->endpoint("subscribe_tcp"));
  ASSERT_TRUE(again);
  EXPECT_EQ((*d)->metric("hoi_refused_per_address_total"), 1);
}

TEST(Access, StalledHalfMessagesAndSlowHeadersAreClosed) {
  std::string yaml = pair_yaml(true);
  yaml.replace(yaml.find("idle_timeout_s: 30"), 18, "idle_timeout_s: 1");
  auto d = Daemon::start("stalls", yaml);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  auto sub = subscriber((*d)->endpoint("subscribe_tcp"));
  auto rig_conn = rig(**d, "steady");
  ASSERT_TRUE(sub && rig_conn);
  // Half a message (a length prefix promising 100 bytes, then 10) and silence.
  auto half = connect_or_die((*d)->endpoint("ingest_tcp"));
  ASSERT_TRUE(half->send_raw(std::string("\x64", 1) + std::string(10, 'x')).ok());
  // Half an HTTP request header.
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket slow(io);
  slow.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), (*d)->port("http")));
  asio::write(slow, asio::buffer(std::string("GET /metrics HTTP/1.1\r\nHost: x\r\n")));
  // Meanwhile the rig streams and its poses flow (the subscriber, silent, has 1 s).
  stream_frames(rig_conn.get(), 20, 60);
  Envelope e;
  EXPECT_TRUE(receive_until(sub.get(), &e, [](const Envelope& m) { return m.has_pose(); }));
  auto err = expect_error(half.get(), 5);
  ASSERT_TRUE(err.ok()) << err.status().to_string();
  EXPECT_EQ(err->code(), Error::UNAVAILABLE);  // idle timeout
  std::string rest;
  boost::system::error_code ec;
  asio::read(slow, asio::dynamic_buffer(rest), ec);  // the daemon closes it
  EXPECT_TRUE(ec == asio::error::eof || ec == asio::error::connection_reset) << ec.message();
  EXPECT_GE((*d)->metric("hoi_slow_requests_total"), 1);
  EXPECT_GE((*d)->metric("hoi_idle_timeouts_total"), 1);
}

// A self-signed certificate for 127.0.0.1 / localhost, made with the openssl tool.
std::string make_certificate(const std::string& dir) {
  fs::create_directories(dir);
  const int rc = run_process(
      {"/usr/bin/openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj",
       "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost", "-keyout",
       dir + "/key.pem", "-out", dir + "/cert.pem"},
      60, dir + "/openssl.log");
  EXPECT_EQ(rc, 0) << read_file(dir + "/openssl.log");
  return dir;
}

TEST(Access, TlsOnTheStreamListeners) {
  if (!fs::exists("/usr/bin/openssl")) GTEST_SKIP() << "openssl not installed";
  const std::string certs = make_certificate(
      (fs::path(test_assets().dir) / ("tls_" + std::to_string(::getpid()))).string());
  auto d = Daemon::start("tls", pair_yaml(true) + "tls: {cert_file: " + certs +
                                    "/cert.pem, key_file: " + certs +
                                    "/key.pem, listeners: [ingest_tcp, subscribe_tcp]}\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string ca = certs + "/cert.pem";
  // Rig and subscriber through TLS, the certificate verified against our CA.
  auto sub_c = StreamClient::connect("tls://" + (*d)->endpoint("subscribe_tcp"), 5, ca);
  ASSERT_TRUE(sub_c.ok()) << sub_c.status().to_string();
  hoi::v1::Hello sh;
  sh.set_role(hoi::v1::ROLE_SUBSCRIBER);
  ASSERT_TRUE((*sub_c)->hello(sh).ok());
  Envelope subscribe;
  subscribe.mutable_subscribe();
  ASSERT_TRUE((*sub_c)->send(subscribe).ok());
  auto rig_c = StreamClient::connect("tls://" + (*d)->endpoint("ingest_tcp"), 5, ca);
  ASSERT_TRUE(rig_c.ok()) << rig_c.status().to_string();
  hoi::v1::Hello rh;
  rh.set_role(hoi::v1::ROLE_RIG);
  rh.set_performer("secure");
  *rh.mutable_skeleton() = sit_motion().skeleton;
  ASSERT_TRUE((*rig_c)->hello(rh).ok());
  stream_frames(rig_c->get(), 5, 100);
  Envelope e;
  EXPECT_TRUE(receive_until(sub_c->get(), &e, [](const Envelope& m) { return m.has_pose(); }));
  // The real tools, end to end.
  const std::string log = certs + "/rig.log";
  EXPECT_EQ(
      run_process({HOI_RIG_BIN, "--server", "tls://" + (*d)->endpoint("ingest_tcp"), "--tls-ca", ca,
                   "--motion", test_assets().sit_bvh, "--performer", "tool", "--rate", "200"},
                  60, log),
      0)
      << read_file(log);
  // Plain TCP on a TLS port: the handshake fails, counted; no Welcome.
  auto plain = connect_or_die((*d)->endpoint("ingest_tcp"));
  hoi::v1::Hello ph = rh;
  ph.set_performer("plain");
  EXPECT_FALSE(plain->hello(ph, 3).ok());
  EXPECT_TRUE((*d)->wait_metric("hoi_tls_handshake_failures_total", 1));
  // A client that does not trust the certificate refuses the daemon.
  const std::string other = make_certificate(certs + "_other");
  auto untrusted =
      StreamClient::connect("tls://" + (*d)->endpoint("ingest_tcp"), 5, other + "/cert.pem");
  EXPECT_FALSE(untrusted.ok());
  auto system_store = StreamClient::connect("tls://" + (*d)->endpoint("ingest_tcp"), 5);
  EXPECT_FALSE(system_store.ok());
  EXPECT_EQ((*d)->metric("hoi_performers"), 2);  // secure and tool; plain never got in
  EXPECT_EQ((*d)->stop(), 0);

  // TLS on every listener, the HTTP port included: curl with our CA gets /healthz and the
  // admin RPC over HTTPS; plain HTTP on that port gets nothing.
  if (fs::exists("/usr/bin/curl")) {
    auto all = Daemon::start("tls_all", pair_yaml(true) + "tls: {cert_file: " + certs +
                                            "/cert.pem, key_file: " + certs + "/key.pem}\n");
    ASSERT_TRUE(all.ok()) << all.status().to_string();
    const std::string https = "https://" + (*all)->endpoint("http");
    const std::string out = certs + "/curl.out";
    EXPECT_EQ(
        run_process({"/usr/bin/curl", "-sf", "--cacert", ca, "-o", out, https + "/healthz"}, 20),
        0);
    EXPECT_EQ(read_file(out), "ok\n");
    EXPECT_EQ(run_process({"/usr/bin/curl", "-sf", "--cacert", ca, "-o", out, "-X", "POST", "-H",
                           "Authorization: Bearer " + admin_token(**all), "-H",
                           "Content-Type: application/json", "-d", "{}",
                           https + "/twirp/hoi.v1.Admin/ListPairs"},
                          20),
              0);
    EXPECT_NE(read_file(out).find("\"pair_id\":\"chairs\""), std::string::npos) << read_file(out);
    EXPECT_NE(run_process({"/usr/bin/curl", "-sf", "-m", "5",
                           "http://" + (*all)->endpoint("http") + "/healthz"},
                          20),
              0);
    EXPECT_NE(run_process({"/usr/bin/curl", "-sf", "-m", "5", https + "/healthz"}, 20),
              0);  // untrusted without the CA
    // wss://: the WebSocket upgrade inside TLS answers 101 (openssl s_client as the client).
    const std::string upgrade = certs + "/upgrade.out";
    const std::string cmd =
        "printf 'GET /v1/stream HTTP/1.1\\r\\nHost: localhost\\r\\nUpgrade: "
        "websocket\\r\\nConnection: Upgrade\\r\\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\\r\\nSec-WebSocket-Version: 13\\r\\n\\r\\n'; "
        "sleep 1) | "
        "/usr/bin/timeout 3 /usr/bin/openssl s_client -quiet -verify_return_error -CAfile " +
        ca + " -connect " + (*all)->endpoint("http") + " > " + upgrade + " 2>/dev/null";
    run_process({"/bin/bash", "-c", "(" + cmd}, 20);
    EXPECT_NE(read_file(upgrade).find("101 Switching Protocols"), std::string::npos)
        << read_file(upgrade);
    auto rig_tls = StreamClient::connect("tls://" + (*all)->endpoint("ingest_tcp"), 5, ca);
    ASSERT_TRUE(rig_tls.ok()) << rig_tls.status().to_string();
    // Our own client over wss://: a subscriber gets the poses of a rig streaming over TLS, and
    // refuses a daemon whose certificate it does not trust.
    auto wss = StreamClient::connect("wss://" + (*all)->endpoint("http") + "/v1/stream", 5, ca);
    ASSERT_TRUE(wss.ok()) << wss.status().to_string();
    EXPECT_TRUE((*wss)->websocket());
    ASSERT_TRUE((*wss)->hello(sh).ok());
    ASSERT_TRUE((*wss)->send(subscribe).ok());
    ASSERT_TRUE((*rig_tls)->hello(rh).ok());
    stream_frames(rig_tls->get(), 5, 100);
    Envelope pose;
    EXPECT_TRUE(receive_until(wss->get(), &pose, [](const Envelope& m) { return m.has_pose(); }));
    EXPECT_FALSE(StreamClient::connect("wss://" + (*all)->endpoint("http") + "/v1/stream", 5,
                                       other + "/cert.pem")
                     .ok());
    EXPECT_EQ((*all)->stop(), 0);
  }

  // A key that is not a key: the daemon refuses to start, naming the files.
  std::ofstream(certs + "/bad.pem") << "not a key\n";
  auto bad = Daemon::start("tls_bad",
                           pair_yaml(true) + "tls: {cert_file: " + certs +
                               "/cert.pem, key_file: " + certs + "/bad.pem}\n",
                           10);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.pem"), std::string::npos) << bad.status().to_string();
}

// SIGKILL at random moments while registrations (map copies, registry rewrites) are in flight:
// after each restart the registry parses, every entry's map is there, and the daemon serves
// exactly the registered pairs.
TEST(Admin, KillDuringRegistrationsLeavesAConsistentStore) {
  const TestAssets& a = test_assets();
  std::mt19937 rng(7);
  std::atomic<int> registered_total{0};
  for (int round = 0; round < 4; ++round) {
    auto d = Daemon::start("admin_kill", pair_yaml(true), 30, /*fresh=*/round == 0);
    ASSERT_TRUE(d.ok()) << d.status().to_string();
    // What survived the last kill is served, and only that.
    const std::string registry = read_file((*d)->dir() + "/store/registry.json");
    hoi::v1::RegistryFile file;
    if (!registry.empty()) {
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(registry, &file).ok()) << registry;
    }
    std::set<std::string> want = {"chairs"};
    for (const auto& e : file.entries()) {
      want.insert(e.pair().pair_id());
      EXPECT_TRUE(fs::exists((*d)->dir() + "/store/maps/" + e.map_sha256() + ".hoimap"))
          << e.DebugString();
    }
    EXPECT_EQ(pair_ids(**d), want) << "round " << round;
    std::error_code ec;  // no maps directory before the first registration
    for (const auto& f : fs::directory_iterator((*d)->dir() + "/store/maps", ec)) {
      EXPECT_EQ(f.path().extension(), ".hoimap") << f.path();  // no temp file left behind
    }
    // Registrations (two different maps, so both copies and rewrites happen) until killed.
    std::atomic<bool> stop{false};
    std::thread client([&] {
      for (int i = 0; !stop.load(); ++i) {
        const std::string id = "r" + std::to_string(round) + "_" + std::to_string(i);
        if (call(**d, "RegisterPair", register_json(id, i % 2 == 0 ? a.map : a.identity_map))
                .status == 200) {
          ++registered_total;
        }
        if (i % 3 == 2) (void)call(**d, "RemovePair", R"({"pair_id":")" + id + "\"}");
      }
    });
    // Kill after a random number (1 to 4) of the round's registrations: the client has
    // already sent the next call, so the kill lands somewhere inside it.
    const int target = registered_total.load() + 1 + static_cast<int>(rng() % 4);
    EXPECT_TRUE(wait_until([&] { return registered_total.load() >= target; }, 30, 0.001));
    (*d)->kill_hard();
    stop = true;
    client.join();
  }
  EXPECT_GE(registered_total.load(), 4);
}

// Disk full: the registry's temp file is a link to /dev/full, so its write fails with ENOSPC.
// The call fails (unavailable, naming the file), the registry and the served pairs stay as
// they were, and the next registration, with space again, succeeds.
TEST(Admin, DiskFullFailsTheCallAndKeepsTheRegistry) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const TestAssets& a = test_assets();
  auto d = Daemon::start("admin_full", pair_yaml(true));
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  ASSERT_EQ(call(**d, "RegisterPair", register_json("first", a.map)).status, 200);
  const std::string registry = (*d)->dir() + "/store/registry.json";
  const std::string before = read_file(registry);
  fs::create_symlink("/dev/full", registry + ".tmp");
  HttpResponse r = call(**d, "RegisterPair", register_json("second", a.identity_map));
  EXPECT_EQ(twirp_code(r), "unavailable") << r.body;
  EXPECT_NE(r.body.find("registry.json.tmp"), std::string::npos) << r.body;
  EXPECT_EQ(read_file(registry), before);
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "first"}));
  // The failed write removed its temp file (the link); the disk fills up again.
  EXPECT_FALSE(fs::exists(fs::symlink_status(registry + ".tmp")));
  fs::create_symlink("/dev/full", registry + ".tmp");
  r = call(**d, "RemovePair", R"({"pair_id":"first"})");  // a removal cannot be written either
  EXPECT_EQ(twirp_code(r), "unavailable") << r.body;
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "first"}));
  EXPECT_EQ(read_file(registry), before);
  // Space again.
  EXPECT_FALSE(fs::exists(fs::symlink_status(registry + ".tmp")));
  EXPECT_EQ(call(**d, "RegisterPair", register_json("second", a.identity_map)).status, 200);
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "first", "second"}));
  EXPECT_EQ((*d)->stop(), 0);
  d = Daemon::start("admin_full", pair_yaml(true), 30, false);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(pair_ids(**d), (std::set<std::string>{"chairs", "first", "second"}));
  // The queue-depth gauges are there (and the metrics stay valid Prometheus text).
  EXPECT_GE((*d)->metric("hoi_outbound_queued_messages"), 0);
  EXPECT_GE((*d)->metric("hoi_frames_queued"), 0);
}

}  // namespace
}  // namespace hoi::test
